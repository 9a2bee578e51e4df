#include "host/pipeline/verify.hpp"

#include "host/crf/marginal_agreement.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/stage_checks.hpp"
#include "host/sgm/census_device.hpp"
#include "host/sgm/sgm_device.hpp"
#include "host/sgm/sgm_fast.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "host/stack/integral.hpp"
#include "host/stumps/classifier.hpp"
#include "kernels_ref/bow_cells.hpp"
#include "kernels_ref/census.hpp"
#include "kernels_ref/integral.hpp"
#include "kernels_ref/sgm.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

namespace matchboost {

namespace {

struct Judgement {
  std::string measured, tolerance;
  bool pass = false;
};

Judgement exact(long long differing, long long total) {
  if (differing == 0) return {"exact (" + std::to_string(total) + " values)", "exact", true};
  return {std::to_string(differing) + " of " + std::to_string(total) + " values differ", "exact", false};
}

// `perturb`: flip one value of the device's result first.
template <typename T, typename Allocator>
Judgement exact(std::vector<T, Allocator> device, const std::vector<T, Allocator>& reference, bool perturb) {
  if (perturb && !device.empty()) device[device.size() / 2] ^= T{1};
  return exact(count_differences<T>(device, reference), static_cast<long long>(reference.size()));
}

// Integral images: the device kernel and the reference on the same planes, the 17
// fixed-point average features (full resolution) and each bag's cell histograms.
Judgement verify_integral_images(const VerifyInput& in, bool perturb) {
  IntegralImageKernel kernel(*in.context);
  std::vector<std::uint32_t> device, reference;
  const auto add = [&](const ChannelPlanes& planes) {
    const std::vector<std::uint32_t> d = kernel.run(planes, 1).sums, r = integral_image_ref(planes, 1).sums;
    device.insert(device.end(), d.begin(), d.end());
    reference.insert(reference.end(), r.begin(), r.end());
  };
  add(in.cpu_mid[0].average_values);
  for (int bag = 0; bag < kBagsOfWords; ++bag)
    add(bow_cell_histograms_ref(in.cpu_mid[0].assignments[static_cast<std::size_t>(bag)], in.first.cols, in.first.rows,
                                in.config.cell, 0, in.config.codebooks[static_cast<std::size_t>(bag)].words));
  return exact(std::move(device), reference, perturb);
}

// Soft assignment: near-ties may rank two words either way; see kMinAssignmentAgreement.
Judgement verify_soft_assignment(const VerifyInput& in, bool perturb) {
  double disagreement = 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    StackIntermediates device = in.device_mid[i];
    if (perturb)  // every word moved: far beyond the tolerance
      for (SoftAssignment& a : device.assignments)
        for (std::uint32_t& w : a.words) w += 1;
    disagreement = std::max(disagreement, 1.0 - assignment_agreement(device, in.cpu_mid[i]));
  }
  char measured[64], tolerance[32];
  std::snprintf(measured, sizeof measured, "%.3f%% of words differ", 100.0 * disagreement);
  std::snprintf(tolerance, sizeof tolerance, "%.3f%%", 100.0 * (1.0 - kMinAssignmentAgreement));
  return {measured, tolerance, disagreement <= 1.0 - kMinAssignmentAgreement};
}

// The device's representation stacks (soft assignment aside): its average-feature
// integrals against the reference's, and its bag-of-words integrals against the
// reference's cell histograms and integrals of the device's own soft assignment.
Judgement verify_stacks(const VerifyInput& in, bool perturb) {
  std::vector<std::uint32_t> device, reference;
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat& image = i == 0 ? in.first : in.second;
    for (int r = 0; r < kRepresentations; ++r) {
      const auto rep = static_cast<Representation>(r);
      const std::vector<std::uint32_t> d = in.device[i].integral(rep).sums;
      const std::vector<std::uint32_t> ref =
          rep == Representation::texton_mean
              ? in.cpu[i].integral(rep).sums
              : integral_image_ref(bow_cell_histograms_ref(in.device_mid[i].assignments[static_cast<std::size_t>(r)],
                                                           image.cols, image.rows, in.config.cell, 0,
                                                           in.config.codebooks[static_cast<std::size_t>(r)].words),
                                   1)
                    .sums;
      device.insert(device.end(), d.begin(), d.end());
      reference.insert(reference.end(), ref.begin(), ref.end());
    }
  }
  return exact(std::move(device), reference, perturb);
}

// The stump evaluation on the device against the reference on the device's own integral
// images (so soft-assignment near-ties do not enter).
Judgement verify_cost_volume(const VerifyInput& in, bool perturb) {
  const RepresentationStack ref1 = RepresentationStack::from_integrals(in.device[0]);
  const RepresentationStack ref2 = RepresentationStack::from_integrals(in.device[1]);
  return exact(response_volume(in.device[0], in.device[1], stumps_for(in.model, in.device[0]), in.candidates, in.context,
                               CpuEvaluation::reference),
               response_volume(ref1, ref2, stumps_for(in.model, ref1), in.candidates, nullptr, CpuEvaluation::reference),
               perturb);
}

// The fast CPU path against the reference on the CPU stacks.
Judgement verify_fast_cpu(const VerifyInput& in, bool perturb) {
  const StumpsByRepresentation stumps = stumps_for(in.model, in.cpu[0]);
  return exact(response_volume(in.cpu[0], in.cpu[1], stumps, in.candidates, nullptr, CpuEvaluation::fast),
               response_volume(in.cpu[0], in.cpu[1], stumps, in.candidates, nullptr, CpuEvaluation::reference),
               perturb);
}

// SGM's input: both images in grey, and the reference's census cost of the pair over the
// stereo candidates' disparities.
struct SgmInput {
  cv::Mat grey_left, grey_right;
  std::vector<std::uint8_t> census_cost;
  int disparities = 0;
  std::span<const std::uint8_t> left_pixels() const { return {grey_left.ptr<std::uint8_t>(), grey_left.total()}; }
  std::span<const std::uint8_t> right_pixels() const { return {grey_right.ptr<std::uint8_t>(), grey_right.total()}; }
};
SgmInput sgm_input(const VerifyInput& in) {
  SgmInput s;
  cv::cvtColor(in.first, s.grey_left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(in.second, s.grey_right, cv::COLOR_BGR2GRAY);
  s.disparities = static_cast<int>(in.candidates.size());
  const int w = in.first.cols, h = in.first.rows;
  s.census_cost = census_cost_volume(census_transform(s.left_pixels(), w, h, {}), census_transform(s.right_pixels(), w, h, {}),
                                     w, h, 0, s.disparities);
  return s;
}

// The 9 x 7 census cost on the device against the reference.
Judgement verify_census(const VerifyInput& in, bool perturb) {
  const SgmInput s = sgm_input(in);
  CensusDeviceKernel kernel(*in.context);
  return exact(kernel.cost_volume(s.left_pixels(), s.right_pixels(), in.first.cols, in.first.rows, {}, 0, s.disparities),
               s.census_cost, perturb);
}

// SGM's aggregation of the census cost with the fused SGM's penalties, on the device and
// on the fast CPU path, against the reference.
template <bool kOnDevice>
Judgement verify_sgm(const VerifyInput& in, bool perturb) {
  const SgmInput s = sgm_input(in);
  const SgmParams params = FusedSgmParams{}.penalties;
  const int w = in.first.cols, h = in.first.rows;
  SgmSums result =
      kOnDevice ? SgmDeviceKernel(*in.context).aggregate(s.census_cost, s.left_pixels(), w, h, s.disparities, params)
                : sgm_aggregate_fast(s.census_cost, s.left_pixels(), w, h, s.disparities, params);
  return exact(std::move(result), sgm_aggregate(s.census_cost, s.left_pixels(), w, h, s.disparities, params), perturb);
}

// The stereo CRF (CrfParams' defaults) on the pair's census cost, on the device against
// the reference: every marginal within kCrfBound, winners the same but at near-ties. The
// default weight (8) carries the device's float rounding further than the tests' weight
// 2 (kMarginalPixelBound): measured max |difference| 3.8e-6 at 96 x 64 x 8 labels,
// 4.6e-6 at 320 x 240 x 64, 1.4e-5 on the full-size Aloe pair at 16 labels, 5 iterations
// each. A wrong term moves marginals by more than 1e-2; 1e-4 lies well between.
constexpr float kCrfBound = 1e-4f;

Judgement verify_crf(const VerifyInput& in, bool perturb) {
  const int labels = static_cast<int>(in.candidates.size());
  const std::vector<float> cost = census_cost(in.first, in.second, 0, labels);
  const StereoVolume volume{in.first.cols, in.first.rows, labels, 0, cost};
  const cv::Mat valid = inverse_match_valid(volume);
  const CrfParams params;
  const MeanFieldResult reference = regularise_stereo(volume, in.first, valid, params).mean_field;
  MeanFieldResult device = regularise_stereo(volume, in.first, valid, params, in.context).mean_field;
  if (perturb && !device.q.empty()) device.q[device.q.size() / 2] += 0.5f;
  const MarginalAgreement a = compare_marginals(reference.q, device.q, labels, kMarginalTieGap, kCrfBound);
  char measured[64], tolerance[32];
  std::snprintf(measured, sizeof measured, "max |q difference| %.2g, %zu winners differ", a.max_abs, a.argmax_differ_not_tie);
  std::snprintf(tolerance, sizeof tolerance, "%.0e", static_cast<double>(kCrfBound));
  return {measured, tolerance, a.acceptable(0.0)};
}

struct VerifyStage {
  const char* name;
  const char* key;
  Judgement (*run)(const VerifyInput&, bool perturb);
};

// Every stage of the pipeline, in pipeline order. A new stage is one more entry here
// with its comparison function.
const std::vector<VerifyStage>& stages() {
  static const std::vector<VerifyStage> stages = {
      {"integral images", "integral", verify_integral_images},
      {"soft assignment", "assign", verify_soft_assignment},
      {"representation stacks", "stack", verify_stacks},
      {"cost volume (vulkan)", "costvolume", verify_cost_volume},
      {"cost volume (fast cpu)", "fastcpu", verify_fast_cpu},
      {"census cost (vulkan)", "census", verify_census},
      {"sgm (vulkan)", "sgm", verify_sgm<true>},
      {"sgm (fast cpu)", "sgmfastcpu", verify_sgm<false>},
      {"crf (vulkan)", "crf", verify_crf},
  };
  return stages;
}

}  // namespace

VerifyInput prepare_verify_input(cv::Mat first, cv::Mat second, model::Model model, int disparities,
                                 const vk::Context& context) {
  VerifyInput in;
  in.first = std::move(first);
  in.second = std::move(second);
  in.model = std::move(model);
  model::validate(in.model);
  in.context = &context;
  in.config = stack_config_for(in.model);
  for (int d = 0; d < std::min(disparities, in.first.cols); ++d) in.candidates.push_back({-d, 0});
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat& image = i == 0 ? in.first : in.second;
    in.cpu.emplace_back(image, in.config, StackPath::cpu_reference, nullptr, nullptr, 0, &in.cpu_mid[i]);
    in.device.emplace_back(image, in.config, StackPath::device, &context, nullptr, 0, &in.device_mid[i]);
  }
  return in;
}

std::vector<std::string> verify_stage_keys() {
  std::vector<std::string> keys;
  for (const VerifyStage& s : stages()) keys.push_back(s.key);
  return keys;
}

std::vector<StageVerdict> verify_stages(const VerifyInput& input, const std::set<std::string>& perturbed,
                                        const std::function<void(const StageVerdict&)>& on_verdict) {
  std::vector<StageVerdict> verdicts;
  for (const VerifyStage& s : stages()) {
    const Judgement j = s.run(input, perturbed.count(s.key) > 0);
    verdicts.push_back({s.name, s.key, j.measured, j.tolerance, j.pass});
    if (on_verdict) on_verdict(verdicts.back());
  }
  return verdicts;
}

}  // namespace matchboost
