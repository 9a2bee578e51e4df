// `matchboost verify`: every stage of the pipeline on the CPU reference and on a Vulkan
// device, on the same input, one row per stage with its measured difference beside the
// tolerance. How a user checks a new GPU or driver against the reference.

#include "host/classifier.hpp"
#include "host/integral.hpp"
#include "host/io/image_input.hpp"
#include "host/model/random_model.hpp"
#include "host/synthetic_image.hpp"
#include "kernels_ref/bow_cells.hpp"
#include "kernels_ref/integral.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "tools/stage_checks.hpp"

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace matchboost::tools {

namespace {

// One judged stage: what was compared, the measured difference, the tolerance.
struct StageVerdict {
  std::string measured;
  std::string tolerance;
  bool pass = false;
};

// What every stage reads: the pair, the model, and both paths' stacks of both images
// (with the intermediates the comparisons need).
struct VerifyInput {
  cv::Mat first, second;
  model::Model model;
  StackConfig config;
  std::vector<CandidateOffset> candidates;
  const vk::Context* context = nullptr;
  std::array<StackIntermediates, 2> cpu_mid, device_mid;
  std::vector<RepresentationStack> cpu, device;  // [0] first image, [1] second
};

// The test hook: MATCHBOOST_VERIFY_PERTURB=<stage key>[,<key>...] alters those stages'
// device results before they are compared, so a test can prove verify fails when a
// stage is wrong.
bool perturbed(const char* key) {
  const char* value = std::getenv("MATCHBOOST_VERIFY_PERTURB");
  if (!value) return false;
  // Built by appending: GCC 12 misreports `"," + std::string` as an overlapping memcpy.
  std::string list(","), wanted(",");
  list += value;
  list += ',';
  wanted += key;
  wanted += ',';
  return list.find(wanted) != std::string::npos;
}

StageVerdict exact(long long differing, long long total) {
  if (differing == 0) return {"exact (" + std::to_string(total) + " values)", "exact", true};
  return {std::to_string(differing) + " of " + std::to_string(total) + " values differ", "exact", false};
}

template <typename T>
StageVerdict exact(std::vector<T> device, const std::vector<T>& reference, const char* key) {
  if (perturbed(key) && !device.empty()) device[device.size() / 2] ^= T{1};
  return exact(count_differences<T>(device, reference), static_cast<long long>(reference.size()));
}

// Integral images: the device kernel and the reference on the same planes, the 17
// fixed-point average features (full resolution) and each bag's cell histograms.
StageVerdict verify_integral_images(const VerifyInput& in) {
  IntegralImageKernel kernel(*in.context);
  std::vector<std::uint32_t> device, reference;
  const auto add = [&](const ChannelPlanes& planes) {
    const std::vector<std::uint32_t> d = kernel.run(planes, 1).sums, r = integral_image_ref(planes, 1).sums;
    device.insert(device.end(), d.begin(), d.end());
    reference.insert(reference.end(), r.begin(), r.end());
  };
  add(in.cpu_mid[0].texton_values);
  for (int bag = 0; bag < kBagsOfWords; ++bag)
    add(bow_cell_histograms_ref(in.cpu_mid[0].assignments[static_cast<std::size_t>(bag)], in.first.cols, in.first.rows,
                                in.config.cell, 0, in.config.codebooks[static_cast<std::size_t>(bag)].words));
  return exact(std::move(device), reference, "integral");
}

// Soft assignment: near-ties may rank two words either way; see kMinAssignmentAgreement.
StageVerdict verify_soft_assignment(const VerifyInput& in) {
  double disagreement = 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    StackIntermediates device = in.device_mid[i];
    if (perturbed("assign"))  // every word moved: far beyond the tolerance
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
StageVerdict verify_stacks(const VerifyInput& in) {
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
  return exact(std::move(device), reference, "stack");
}

// The stump evaluation on the device against the reference on the device's own integral
// images (so soft-assignment near-ties do not enter).
StageVerdict verify_cost_volume(const VerifyInput& in) {
  const RepresentationStack ref1 = RepresentationStack::from_integrals(in.device[0]);
  const RepresentationStack ref2 = RepresentationStack::from_integrals(in.device[1]);
  return exact(response_volume(in.device[0], in.device[1], stumps_for(in.model, in.device[0]), in.candidates, in.context,
                               CpuEvaluation::reference),
               response_volume(ref1, ref2, stumps_for(in.model, ref1), in.candidates, nullptr, CpuEvaluation::reference),
               "costvolume");
}

// The fast CPU path (`--fast-cpu`) against the reference on the CPU stacks.
StageVerdict verify_fast_cpu(const VerifyInput& in) {
  const StumpsByRepresentation stumps = stumps_for(in.model, in.cpu[0]);
  return exact(response_volume(in.cpu[0], in.cpu[1], stumps, in.candidates, nullptr, CpuEvaluation::fast),
               response_volume(in.cpu[0], in.cpu[1], stumps, in.candidates, nullptr, CpuEvaluation::reference),
               "fastcpu");
}

struct VerifyStage {
  const char* name;
  const char* key;  // MATCHBOOST_VERIFY_PERTURB value
  std::function<StageVerdict(const VerifyInput&)> run;
};

// Every stage of the pipeline, in pipeline order. A new stage (the CRF, when it lands)
// is one more entry here with its comparison function.
const std::vector<VerifyStage>& verify_stages() {
  static const std::vector<VerifyStage> stages = {
      {"integral images", "integral", verify_integral_images},
      {"soft assignment", "assign", verify_soft_assignment},
      {"representation stacks", "stack", verify_stacks},
      {"cost volume (vulkan)", "costvolume", verify_cost_volume},
      {"cost volume (fast cpu)", "fastcpu", verify_fast_cpu},
  };
  return stages;
}

}  // namespace

int run_verify(std::span<char* const> args) {
  std::string keys;
  for (const VerifyStage& s : verify_stages()) {
    if (!keys.empty()) keys += ", ";
    keys += s.key;
  }
  cli::ArgParser parser("verify",
                        "Run every stage on the CPU reference and on the Vulkan device on the same input and print\n"
                        "one row per stage: the measured difference beside its tolerance (exact, but for soft\n"
                        "assignment's near-ties), pass or fail. Exit status 1 when a stage fails. Without LEFT\n"
                        "RIGHT, a textured stereo pair of --size is generated; without --model, a seeded random\n"
                        "model over the shipped vocabularies cut to --words words.\n\n"
                        "Test hook: MATCHBOOST_VERIFY_PERTURB=KEY[,KEY...] alters the device result of those stages\n"
                        "before they are compared (KEY: " + keys + "), so verify must fail.");
  parser.optional_positional("LEFT", "first image (with RIGHT)");
  parser.optional_positional("RIGHT", "second image");
  cli::add_device_option(parser);
  parser.option("size", "WxH", "96x64", "size of the generated pair");
  parser.option("model", "FILE", "", "classifier model (default: random, see --stumps, --words)");
  parser.option("stumps", "M", "200", "stumps of the random model");
  parser.option("words", "N", "16", "words per vocabulary of the random model; 0 = all 512 (slow on lavapipe)");
  parser.option("disparities", "D", "8", "cost volume: stereo disparities 0 .. D-1");
  parser.flag("validation", "enable the Vulkan validation layer; any message fails verify");
  if (!parser.parse(args, std::cout)) return 0;
  if (parser.positional_count() == 1) throw cli::UsageError("verify: give both LEFT and RIGHT, or neither");
  const int disparities = parser.get_int("disparities");
  if (disparities < 1) throw cli::UsageError("verify: --disparities must be positive");

  // Before the input: the device stacks in it must go before the device does.
  vk::Context context({parser.get("device"), parser.is_set("validation")});
  VerifyInput in;
  in.context = &context;
  std::string input_text;
  if (parser.positional_count() == 2) {
    in.first = io::read_colour(parser.positional_value(0));
    in.second = io::read_colour(parser.positional_value(1));
    if (in.first.size() != in.second.size())
      throw std::runtime_error(parser.positional_value(0) + " and " + parser.positional_value(1) + " differ in size");
    input_text = parser.positional_value(0) + " " + parser.positional_value(1);
  } else {
    int width = 0, height = 0;
    char end = 0;
    if (std::sscanf(parser.get("size").c_str(), "%dx%d%c", &width, &height, &end) != 2 || width < 8 || height < 8)
      throw cli::UsageError("verify: --size expects WxH of at least 8x8, got '" + parser.get("size") + "'");
    std::tie(in.first, in.second) = synthetic_stereo_pair(width, height, 3, 1);
    input_text = "generated textured pair (disparity 3)";
  }
  std::string model_text;
  if (!parser.get("model").empty()) {
    in.model = model::load_model(parser.get("model"));
    model_text = parser.get("model");
  } else {
    const StackConfig shipped = vocabularies_cut_to(kShippedCodebookFile, parser.get_int("words"), "verify");
    model::RandomModelParams params;
    params.stumps = parser.get_int("stumps");
    in.model = model::random_model({shipped.codebooks.begin(), shipped.codebooks.end()}, params);
    model_text = "random, " + std::to_string(params.stumps) + " stumps, " + std::to_string(shipped.codebooks[0].words) + " words";
  }
  model::validate(in.model);
  in.config = stack_config_for(in.model);
  for (int d = 0; d < std::min(disparities, in.first.cols); ++d) in.candidates.push_back({-d, 0});

  std::printf("verify: device %s\n  input %dx%d: %s\n  model %s\n\n", context.info().describe().c_str(), in.first.cols,
              in.first.rows, input_text.c_str(), model_text.c_str());
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat& image = i == 0 ? in.first : in.second;
    in.cpu.emplace_back(image, in.config, StackPath::cpu_reference, nullptr, nullptr, 0, &in.cpu_mid[i]);
    in.device.emplace_back(image, in.config, StackPath::device, &context, nullptr, 0, &in.device_mid[i]);
  }

  std::printf("%-24s %-40s %-10s %s\n", "stage", "measured", "tolerance", "result");
  int failures = 0;
  for (const VerifyStage& stage : verify_stages()) {
    const StageVerdict v = stage.run(in);
    failures += !v.pass;
    std::printf("%-24s %-40s %-10s %s\n", stage.name, v.measured.c_str(), v.tolerance.c_str(), v.pass ? "pass" : "FAIL");
    std::fflush(stdout);
  }
  if (const auto messages = context.take_validation_messages(); !messages.empty()) {
    std::printf("\nverify: %zu Vulkan validation message(s); first: %s\n", messages.size(), messages.front().c_str());
    ++failures;
  }
  std::printf("\nverify: %s\n", failures == 0 ? "every stage matches the reference"
                                              : (std::to_string(failures) + " check(s) failed").c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace matchboost::tools
