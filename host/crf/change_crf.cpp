#include "host/crf/change_crf.hpp"

#include "host/crf/device_mean_field.hpp"
#include "host/crf/stereo_crf.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace matchboost {

namespace {

constexpr float kLeastProbability = 1e-6f;

}  // namespace

CrfParams change_crf_defaults() {
  CrfParams params;
  params.sigma_pln = 0.3f;
  params.weight = 4.0f;
  return params;
}

ChangeCrfResult regularise_change(const cv::Mat& change_probability, const cv::Mat& after_bgr, const CrfParams& params,
                                  const vk::Context* device) {
  if (params.planarity) throw std::invalid_argument("change CRF: local planes are for disparities (planarity off)");
  if (change_probability.type() != CV_32FC1 || after_bgr.type() != CV_8UC3 || change_probability.size() != after_bgr.size())
    throw std::invalid_argument("change CRF: needs a CV_32FC1 probability and a CV_8UC3 image of its size");
  std::vector<float> unary(change_probability.total() * 2);
  std::size_t i = 0;
  for (int y = 0; y < change_probability.rows; ++y) {
    const float* p = change_probability.ptr<float>(y);
    for (int x = 0; x < change_probability.cols; ++x, i += 2) {
      const float probability = std::clamp(p[x], kLeastProbability, 1.0f - kLeastProbability);
      unary[i] = -std::log(1.0f - probability);
      unary[i + 1] = -std::log(probability);
    }
  }
  const std::vector<float> colour = crf_colour(after_bgr);
  const CrfImage image{after_bgr.cols, after_bgr.rows, colour};
  ChangeCrfResult result;
  result.mean_field = device ? DeviceMeanField(*device, image, 2, params).run(unary) : mean_field(image, unary, 2, params);
  result.change = cv::Mat(change_probability.size(), CV_32FC1);
  const float* changed = result.mean_field.q.data() + 1;  // each pixel's second marginal
  for (int y = 0; y < result.change.rows; ++y) {
    float* out = result.change.ptr<float>(y);
    for (int x = 0; x < result.change.cols; ++x, changed += 2) out[x] = *changed;
  }
  return result;
}

}  // namespace matchboost
