#include "host/flow/flow_refinement.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace matchboost {

namespace {

constexpr double kFillColourSigma = 10.0;  // grey levels
constexpr int kFirstFillRadius = 2;

// The weighted mean of the valid flow within `radius` of (x, y), false where none is valid.
bool fill_from_window(const cv::Mat& flow, const cv::Mat& valid, const cv::Mat& image, int x, int y, int radius,
                      cv::Vec2f& filled) {
  const cv::Vec3b centre = image.at<cv::Vec3b>(y, x);
  double u = 0.0, v = 0.0, total = 0.0;
  for (int qy = std::max(0, y - radius); qy <= std::min(flow.rows - 1, y + radius); ++qy)
    for (int qx = std::max(0, x - radius); qx <= std::min(flow.cols - 1, x + radius); ++qx) {
      if (valid.at<std::uint8_t>(qy, qx) == 0) continue;
      const cv::Vec3b c = image.at<cv::Vec3b>(qy, qx);
      double distance2 = 0.0;
      for (int k = 0; k < 3; ++k) distance2 += (c[k] - centre[k]) * (c[k] - centre[k]);
      // A floor keeps a window of only dissimilar colours from weighing nothing.
      const double w = std::max(1e-6, std::exp(-distance2 / (2.0 * kFillColourSigma * kFillColourSigma)));
      const cv::Vec2f f = flow.at<cv::Vec2f>(qy, qx);
      u += w * f[0];
      v += w * f[1];
      total += w;
    }
  if (total == 0.0) return false;
  filled = {static_cast<float>(u / total), static_cast<float>(v / total)};
  return true;
}

void check_frames(const cv::Mat& first, const cv::Mat& second) {
  if (first.type() != CV_8UC3 || second.type() != CV_8UC3 || first.size() != second.size())
    throw std::invalid_argument("refine_flow: the frames must be CV_8UC3 of one size");
}

cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

cv::Mat shrunk(const cv::Mat& image, cv::Size size) {
  if (image.size() == size) return image;
  cv::Mat resized;
  cv::resize(image, resized, size, 0, 0, cv::INTER_AREA);
  return resized;
}

}  // namespace

cv::Mat fill_invalid_flow(const cv::Mat& flow, const cv::Mat& valid, const cv::Mat& image) {
  if (flow.type() != CV_32FC2 || valid.type() != CV_8UC1 || image.type() != CV_8UC3 || valid.size() != flow.size() ||
      image.size() != flow.size())
    throw std::invalid_argument("fill_invalid_flow: needs CV_32FC2 flow, CV_8UC1 validity and a CV_8UC3 image of one size");
  cv::Mat filled = flow.clone();
  if (cv::countNonZero(valid) == 0) return filled;
  const int largest_radius = std::max(flow.cols, flow.rows);
  for (int y = 0; y < flow.rows; ++y)
    for (int x = 0; x < flow.cols; ++x) {
      if (valid.at<std::uint8_t>(y, x) != 0) continue;
      cv::Vec2f f;
      for (int radius = kFirstFillRadius;; radius *= 2)
        if (fill_from_window(flow, valid, image, x, y, std::min(radius, largest_radius), f) || radius >= largest_radius) break;
      filled.at<cv::Vec2f>(y, x) = f;
    }
  return filled;
}

cv::Mat resize_flow(const cv::Mat& flow, cv::Size size) {
  if (flow.size() == size) return flow.clone();
  cv::Mat resized;
  cv::resize(flow, resized, size, 0, 0, cv::INTER_LINEAR);
  const double sx = static_cast<double>(size.width) / flow.cols, sy = static_cast<double>(size.height) / flow.rows;
  cv::multiply(resized, cv::Scalar(sx, sy), resized);
  return resized;
}

cv::Mat refine_flow(const cv::Mat& coarse, const cv::Mat& coarse_valid, const cv::Mat& first, const cv::Mat& second,
                    const FlowRefinementParams& params) {
  check_frames(first, second);
  if (coarse.type() != CV_32FC2 || coarse.cols > first.cols || coarse.rows > first.rows || coarse.empty())
    throw std::invalid_argument("refine_flow: the coarse flow must be CV_32FC2, at most the frames' size");
  if (!coarse_valid.empty() && (coarse_valid.type() != CV_8UC1 || coarse_valid.size() != coarse.size()))
    throw std::invalid_argument("refine_flow: the coarse validity must be CV_8UC1 of the coarse flow's size");

  cv::Mat flow = coarse_valid.empty() ? coarse : fill_invalid_flow(coarse, coarse_valid, shrunk(first, coarse.size()));
  // The octaves of the frames above the coarse size, coarsest first; a size within a
  // pixel of the coarse one is the coarse size itself (rounding of the matching scale).
  std::vector<cv::Size> sizes{first.size()};
  for (cv::Size s = first.size(); s.width / 2 > coarse.cols + 1 && s.height / 2 > coarse.rows + 1;)
    sizes.push_back(s = {s.width / 2, s.height / 2});
  if (coarse.size() != first.size()) sizes.push_back(coarse.size());

  const cv::Mat first_grey = grey(first), second_grey = grey(second);
  for (auto size = sizes.rbegin(); size != sizes.rend(); ++size) {
    flow = resize_flow(flow, *size);  // a copy, also at the coarse size: the refinement writes into it
    refine_at_size(shrunk(first_grey, *size), shrunk(second_grey, *size), flow, params);
  }
  return flow;
}

void refine_at_size(const cv::Mat& first_grey, const cv::Mat& second_grey, cv::Mat& flow,
                    const FlowRefinementParams& params) {
  const cv::Ptr<cv::VariationalRefinement> refinement = cv::VariationalRefinement::create();
  refinement->setAlpha(params.alpha);
  refinement->setDelta(params.delta);
  refinement->setGamma(params.gamma);
  refinement->setFixedPointIterations(params.fixed_point_iterations);
  refinement->setSorIterations(params.sor_iterations);
  refinement->setOmega(params.omega);
  refinement->calc(first_grey, second_grey, flow);
}

}  // namespace matchboost
