#include "host/crf/stereo_crf.hpp"
#include "host/disparity.hpp"
#include "tools/bench_stages.hpp"

#include <cmath>
#include <cstdlib>

namespace matchboost::tools {

namespace {

// cost(x, d) = sum of |left(x) - right(x - d)| over B, G, R, / 64: a cheap real-image
// volume (NaN where x - d leaves the right image), so the marginals behave as on real data.
std::vector<float> absolute_difference_volume(const cv::Mat& left, const cv::Mat& right, int labels) {
  std::vector<float> cost;
  cost.reserve(left.total() * static_cast<std::size_t>(labels));
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      for (int d = 0; d < labels; ++d) {
        if (x - d < 0) {
          cost.push_back(NAN);
          continue;
        }
        const cv::Vec3b a = left.at<cv::Vec3b>(y, x), b = right.at<cv::Vec3b>(y, x - d);
        cost.push_back(static_cast<float>(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2])) / 64.0f);
      }
  return cost;
}

}  // namespace

std::vector<BenchRow> bench_crf(const cv::Mat& left, const cv::Mat& right, const CrfBenchOptions& options) {
  const std::vector<float> cost = absolute_difference_volume(left, right, options.labels);
  const StereoVolume volume{left.cols, left.rows, options.labels, 0, cost};
  const cv::Mat valid = inverse_match_valid(volume);
  const long long pixels = static_cast<long long>(left.cols) * left.rows;
  std::vector<BenchRow> rows;
  for (const bool planarity : {false, true}) {
    CrfParams params;
    params.iterations = options.iterations;
    params.convergence = 0.0f;  // time every iteration asked for
    params.planarity = planarity;
    const MeanFieldResult r = regularise_stereo(volume, left, valid, params).mean_field;
    const double ms = median(r.iteration_ms);
    const double rate = static_cast<double>(pixels) * options.labels / (ms * 1e-3);
    rows.push_back({"crf", std::to_string(options.labels) + " labels" + (planarity ? " planarity" : " flat"), "reference",
                    ms, pixels, 0.0,
                    "\"labels\":" + std::to_string(options.labels) + ",\"iterations\":" + std::to_string(r.iterations) +
                        ",\"ms_per_iteration\":" + std::to_string(ms) + ",\"pixel_labels_per_s\":" + std::to_string(rate)});
  }
  return rows;
}

}  // namespace matchboost::tools
