#include "tools/bench_stages.hpp"

#include "host/pipeline/stage_checks.hpp"
#include "host/stack/integral.hpp"
#include "kernels_ref/integral.hpp"

#include <chrono>
#include <map>
#include <stdexcept>

namespace matchboost::tools {

namespace {

ChannelPlanes colour_channels(const cv::Mat& bgr, int channels) {
  ChannelPlanes planes(bgr.cols, bgr.rows, channels);
  for (int c = 0; c < channels; ++c) {
    std::int32_t* out = planes.plane(c);
    for (int y = 0; y < bgr.rows; ++y) {
      const auto* row = bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < bgr.cols; ++x) *out++ = row[x][c % 3];
    }
  }
  return planes;
}

std::vector<BenchRow> bench_integral_variant(IntegralImageKernel& kernel, const std::vector<ChannelPlanes>& pair,
                                             int cell, int repeat, const std::string& variant) {
  long long pixels = 0;
  double bytes = 0.0;
  for (const ChannelPlanes& p : pair) {
    pixels += static_cast<long long>(p.plane_size());
    bytes += static_cast<double>(p.values.size() * sizeof(std::int32_t) +
                                 integral_shape_for(p, cell).total_size() * sizeof(std::uint32_t));
  }
  std::vector<IntegralPlanes> reference;
  std::vector<double> cpu_ms, wall_ms, kernel_ms, transfer_ms;
  int chunks = 0;
  for (int i = 0; i < repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<IntegralPlanes> out;
    for (const ChannelPlanes& p : pair) out.push_back(integral_image_ref(p, cell));
    cpu_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (reference.empty()) reference = std::move(out);
  }
  for (int i = 0; i < repeat; ++i) {
    double wall = 0.0, kernels = 0.0, transfers = 0.0;
    for (std::size_t k = 0; k < pair.size(); ++k) {
      IntegralRunStats stats;
      if (kernel.run(pair[k], cell, &stats).sums != reference[k].sums)
        throw std::runtime_error("integral image (" + variant + "): device result differs from the CPU reference");
      wall += stats.wall_ms;
      kernels += stats.kernel_ms();
      transfers += stats.transfer_ms;
      chunks = stats.chunks;
    }
    wall_ms.push_back(wall);
    kernel_ms.push_back(kernels);
    transfer_ms.push_back(transfers);
  }
  const std::string device_extra = "\"chunks\":" + std::to_string(chunks) +
                                   ",\"transfer_ms\":" + std::to_string(median(transfer_ms));
  return {BenchRow{"integral", variant, "reference", median(cpu_ms), pixels, bytes, ""},
          BenchRow{"integral", variant, "vulkan", median(wall_ms), pixels, bytes, device_extra},
          BenchRow{"integral", variant, "vulkan_kernels", median(kernel_ms), pixels, bytes, ""}};
}

// Stage times of one stack build, summed by stage name.
std::map<std::string, double> by_stage(const std::vector<StageTime>& times) {
  std::map<std::string, double> sums;
  for (const StageTime& t : times) sums[t.stage] += t.ms;
  return sums;
}

}  // namespace

std::vector<BenchRow> bench_integral_images(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                            const IntegralBenchOptions& options) {
  IntegralImageKernel kernel(context);
  std::vector<BenchRow> rows;
  const auto add = [&](int channels, int cell, const std::string& variant) {
    const std::vector<ChannelPlanes> pair{colour_channels(left, channels), colour_channels(right, channels)};
    for (BenchRow& row : bench_integral_variant(kernel, pair, cell, options.repeat, variant)) rows.push_back(std::move(row));
  };
  add(options.channels, 1, "pair full " + std::to_string(options.channels) + " ch");
  add(options.grid_channels, options.cell, "pair grid " + std::to_string(options.grid_channels) + " ch");
  return rows;
}

std::vector<BenchRow> bench_representation_stack(const vk::Context& context, const cv::Mat& image,
                                                 const StackConfig& config) {
  const long long pixels = static_cast<long long>(image.cols) * image.rows;
  std::vector<StageTime> cpu_times, fast_times, device_times;
  StackIntermediates cpu_mid, fast_mid, device_mid;
  RepresentationStack cpu(image, config, StackPath::cpu_reference, nullptr, &cpu_times, 0, &cpu_mid);
  RepresentationStack fast(image, config, StackPath::cpu_fast, nullptr, &fast_times, 0, &fast_mid);
  RepresentationStack device(image, config, StackPath::device, &context, &device_times, 0, &device_mid);

  if (cpu.integral(Representation::texton_mean).sums != device.integral(Representation::texton_mean).sums)
    throw std::runtime_error("representation stack: device average features differ from the CPU reference");
  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    const auto b = static_cast<std::size_t>(bag);
    if (fast_mid.assignments[b].words != cpu_mid.assignments[b].words ||
        fast_mid.assignments[b].weights != cpu_mid.assignments[b].weights)
      throw std::runtime_error("representation stack: the fast CPU soft assignment differs from the reference");
  }
  const double agreement = assignment_agreement(cpu_mid, device_mid);
  if (agreement < kMinAssignmentAgreement)
    throw std::runtime_error("representation stack: device soft assignment agrees with the reference on only " +
                             std::to_string(100.0 * agreement) + "% of (pixel, rank) entries");

  const std::map<std::string, double> cpu_ms = by_stage(cpu_times), fast_ms = by_stage(fast_times),
                                      device_ms = by_stage(device_times);
  const std::string words = std::to_string(config.codebooks[0].words) + " words";
  std::vector<BenchRow> rows;
  for (const char* stage : {"texton", "sift", "ltp", "selfsim"})
    rows.push_back({stage, "descriptor", "cpu", cpu_ms.at(stage), pixels, 0.0, ""});
  rows.push_back({"assign", words, "reference", cpu_ms.at("assign"), pixels, 0.0, ""});
  rows.push_back({"assign", words, "cpu", fast_ms.at("assign"), pixels, 0.0, "\"equal_to_reference\":true"});
  rows.push_back({"assign", words, "vulkan", device_ms.at("assign"), pixels, 0.0,
                  "\"agreement_with_cpu\":" + std::to_string(agreement)});
  rows.push_back({"integral", "stack 5 representations", "reference", cpu_ms.at("integral"), pixels, 0.0, ""});
  rows.push_back({"integral", "stack 5 representations", "vulkan", device_ms.at("integral"), pixels, 0.0, ""});
  return rows;
}

}  // namespace matchboost::tools

#include "host/model/random_model.hpp"
#include "host/pipeline/matcher.hpp"
#include "host/stumps/classifier.hpp"
#include "host/stumps/cost_volume.hpp"

namespace matchboost::tools {

std::vector<BenchRow> bench_cost_volume(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                        const StackConfig& config, const CostVolumeBenchOptions& options) {
  model::RandomModelParams params;
  params.stumps = options.stumps;
  const model::Model m = model::random_model({config.codebooks.begin(), config.codebooks.end()}, params);
  const std::vector<CandidateOffset> candidates = stereo_candidates(0, options.disparities - 1);
  std::vector<BenchRow> rows;
  const std::string variant = std::to_string(options.disparities) + " d x " + std::to_string(options.stumps) + " stumps";
  // A row for `height` rows of the crop evaluated in `ms`.
  const auto add_row = [&](const char* path, double ms, int height, const std::string& more) {
    const long long part = static_cast<long long>(left.cols) * height;
    const std::string extra = "\"width\":" + std::to_string(left.cols) + ",\"height\":" + std::to_string(height) +
                              ",\"candidates\":" + std::to_string(options.disparities) +
                              ",\"stumps\":" + std::to_string(options.stumps) + ",\"seconds\":" + std::to_string(ms * 1e-3) + more;
    rows.push_back({"costvolume", variant, path, ms, part, 0.0, extra, static_cast<double>(part) * options.disparities,
                    static_cast<double>(part) * options.disparities * options.stumps});
  };
  const auto measure = [&](const RepresentationStack& a, const RepresentationStack& b, const vk::Context* ctx,
                           CpuEvaluation evaluation, const char* path) {
    const StumpsByRepresentation stumps = stumps_for(m, a);
    std::vector<std::int32_t> first_row;  // checked against the reference run
    const auto start = std::chrono::steady_clock::now();
    CostVolumeStats stats;
    compute_cost_volume(
        a, b, stumps, candidates,
        [&](int row_begin, int, std::span<const std::int32_t> acc) {
          if (row_begin == 0) first_row.assign(acc.begin(), acc.begin() + left.cols * options.disparities);
        },
        ctx, 0, 0, &stats, evaluation);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    add_row(path, ms, left.rows, ctx ? ",\"kernel_ms\":" + std::to_string(stats.kernel_ms) : std::string());
    return first_row;
  };
  const RepresentationStack cpu1(left, config, StackPath::cpu_reference), cpu2(right, config, StackPath::cpu_reference);
  const int reference_rows = options.reference_rows > 0 ? std::min(options.reference_rows, left.rows) : left.rows;
  std::vector<std::int32_t> reference;
  if (reference_rows == left.rows) {
    reference = measure(cpu1, cpu2, nullptr, CpuEvaluation::reference, "reference");
  } else {  // the first rows only: rates per pixel compare with the other paths
    const StumpsByRepresentation stumps = stumps_for(m, cpu1);
    std::vector<std::int32_t> acc(static_cast<std::size_t>(reference_rows) * static_cast<std::size_t>(left.cols) *
                                  candidates.size());
    const auto start = std::chrono::steady_clock::now();
    accumulate_cost_rows(cpu1, cpu2, stumps, candidates, 0, reference_rows, acc);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    add_row("reference", ms, reference_rows, "");
    reference.assign(acc.begin(), acc.begin() + left.cols * options.disparities);
  }
  if (measure(cpu1, cpu2, nullptr, CpuEvaluation::fast, "cpu") != reference)
    throw std::runtime_error("cost volume: the fast CPU path differs from the reference");
  // The device's own stacks (their soft assignments may differ from the CPU's at
  // near-ties, so its volume is checked against the reference on its own integrals).
  const RepresentationStack gpu1(left, config, StackPath::device, &context), gpu2(right, config, StackPath::device, &context);
  const std::vector<std::int32_t> device = measure(gpu1, gpu2, &context, CpuEvaluation::reference, "vulkan");
  const RepresentationStack ref1 = RepresentationStack::from_integrals(gpu1), ref2 = RepresentationStack::from_integrals(gpu2);
  std::vector<std::int32_t> device_reference;
  compute_cost_volume(
      ref1, ref2, stumps_for(m, ref1), candidates,
      [&](int row_begin, int, std::span<const std::int32_t> acc) {
        if (row_begin == 0) device_reference.assign(acc.begin(), acc.begin() + left.cols * options.disparities);
      },
      nullptr, 0, 0, nullptr, CpuEvaluation::fast);
  if (device != device_reference) throw std::runtime_error("cost volume: the Vulkan result differs from the reference");
  return rows;
}

}  // namespace matchboost::tools
