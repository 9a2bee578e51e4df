// `matchboost bench --stages sgm`: SGM's aggregation on the reference, the fast CPU path
// and the Vulkan device (each checked equal to the reference), and the whole census + SGM
// chain beside OpenCV's StereoSGBM on the same pair, in one run.

#include "host/evaluation/baselines.hpp"
#include "host/sgm/sgm_device.hpp"
#include "host/sgm/sgm_fast.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "tools/bench_stages.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

namespace matchboost::tools {

namespace {

template <typename Run>
double timed_ms(const Run& run) {
  const auto start = std::chrono::steady_clock::now();
  run();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The median of `repeat` timed runs after an untimed one: the first run of a process pays
// for memory the system has not handed it yet (on a virtual machine, several times the
// work itself), which no later volume of the same size pays again.
template <typename Run>
double warm_median_ms(int repeat, const Run& run) {
  run();
  std::vector<double> ms;
  for (int i = 0; i < repeat; ++i) ms.push_back(timed_ms(run));
  return median(std::move(ms));
}

}  // namespace

std::vector<BenchRow> bench_sgm(const vk::Context& context, const cv::Mat& left, const cv::Mat& right, int disparities,
                                int repeat) {
  if (disparities < 1 || repeat < 1) throw std::invalid_argument("bench sgm: at least one disparity and one repetition");
  cv::Mat grey_left, grey_right;
  cv::cvtColor(left, grey_left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(right, grey_right, cv::COLOR_BGR2GRAY);
  const int width = left.cols, height = left.rows;
  const std::span<const std::uint8_t> grey(grey_left.ptr<std::uint8_t>(), grey_left.total());
  const CensusWindow window;
  const std::vector<std::uint8_t> cost = census_cost_volume(
      census_transform(grey, width, height, window),
      census_transform({grey_right.ptr<std::uint8_t>(), grey_right.total()}, width, height, window), width, height, 0,
      disparities);
  const SgmParams params;
  SgmSums reference, fast;
  const double reference_ms = warm_median_ms(repeat, [&] { reference = sgm_aggregate(cost, grey, width, height, disparities, params); });
  const double fast_ms = warm_median_ms(repeat, [&] { fast = sgm_aggregate_fast(cost, grey, width, height, disparities, params); });
  if (fast != reference) throw std::runtime_error("bench sgm: the fast CPU aggregation differs from the reference");
  SgmDeviceKernel device_kernel(context);
  device_kernel.aggregate(cost, grey, width, height, disparities, params);  // pipelines built, not timed
  SgmRunStats device_stats;
  if (device_kernel.aggregate(cost, grey, width, height, disparities, params, &device_stats) != reference)
    throw std::runtime_error("bench sgm: the Vulkan aggregation differs from the reference");
  cv::Mat chain_cpu, chain_device;
  const double chain_ms = warm_median_ms(repeat, [&] { chain_cpu = census_sgm_disparity(left, right, disparities - 1); });
  const double chain_device_ms =
      warm_median_ms(repeat, [&] { chain_device = census_sgm_disparity(left, right, disparities - 1, {}, {}, &context); });
  if (chain_cpu.size() != chain_device.size() ||
      std::memcmp(chain_cpu.data, chain_device.data, chain_cpu.total() * sizeof(float)) != 0)
    throw std::runtime_error("bench sgm: the census + SGM disparities on Vulkan differ from the CPU's");
  const double sgbm_ms = warm_median_ms(repeat, [&] { evaluation::sgbm_disparity(left, right, disparities - 1); });

  const long long pixels = static_cast<long long>(width) * height;
  const double cells = static_cast<double>(pixels) * disparities;
  const std::string variant = std::to_string(disparities) + " d x 8 paths";
  const auto row = [&](const char* stage, const char* path, double ms, const std::string& what) {
    BenchRow r{stage, what, path, ms, pixels, 0.0, ""};
    r.candidates = cells;
    r.extra_json = "\"path_updates_per_s\":" + std::to_string(cells * kSgmPaths / (ms * 1e-3));
    return r;
  };
  BenchRow device_row = row("sgm", "vulkan", device_stats.wall_ms, variant);
  device_row.extra_json += ",\"kernel_ms\":" + std::to_string(device_stats.kernel_ms) +
                           ",\"bands\":" + std::to_string(device_stats.bands);
  return {row("sgm", "reference", reference_ms, variant), row("sgm", "cpu", fast_ms, variant), device_row,
          row("sgm", "vulkan_kernels", device_stats.kernel_ms, variant),
          row("sgm_chain", "cpu", chain_ms, "census + SGM, " + std::to_string(disparities) + " d"),
          row("sgm_chain", "vulkan", chain_device_ms, "census + SGM, " + std::to_string(disparities) + " d"),
          row("sgm_chain", "opencv_sgbm", sgbm_ms, "StereoSGBM, " + std::to_string(disparities) + " d")};
}

}  // namespace matchboost::tools
