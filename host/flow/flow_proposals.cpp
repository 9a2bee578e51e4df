#include "host/flow/flow_proposals.hpp"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <vector>

namespace matchboost {

namespace {

cv::Mat grey_float(const cv::Mat& bgr) {
  cv::Mat grey, out;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(out, CV_32F);
  return out;
}

cv::Mat absolute_gradient_difference(const cv::Mat& a, const cv::Mat& b, int dx, int dy) {
  cv::Mat ga, gb, difference;
  cv::Sobel(a, ga, CV_32F, dx, dy);
  cv::Sobel(b, gb, CV_32F, dx, dy);
  cv::absdiff(ga, gb, difference);
  return difference;
}

// The second frame sampled at x + flow(x).
cv::Mat warped(const cv::Mat& second, const cv::Mat& flow) {
  cv::Mat map(flow.size(), CV_32FC2);
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x) m[x] = {static_cast<float>(x) + f[x][0], static_cast<float>(y) + f[x][1]};
  }
  cv::Mat out;
  cv::remap(second, out, map, cv::Mat(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

void check(const cv::Mat& first, const cv::Mat& second, const FlowProposalFusion& params) {
  if (first.type() != CV_8UC3 || second.type() != CV_8UC3 || first.size() != second.size())
    throw std::invalid_argument("flow proposals: the frames must be CV_8UC3 of one size");
  if (params.window_radius < 0 || !(params.gradient_weight >= 0.0f) || params.median < 1 || params.median % 2 == 0)
    throw std::invalid_argument("flow proposals: needs a window radius >= 0, a gradient weight >= 0 and an odd median side");
}

cv::Mat windowed_error(const cv::Mat& first_grey, const cv::Mat& second_grey, const cv::Mat& flow,
                       const FlowProposalFusion& params) {
  if (flow.type() != CV_32FC2 || flow.size() != first_grey.size())
    throw std::invalid_argument("flow proposals: every flow must be CV_32FC2 of the frames' size");
  const cv::Mat second_warped = warped(second_grey, flow);
  cv::Mat error;
  cv::absdiff(first_grey, second_warped, error);
  if (params.gradient_weight > 0.0f)
    error += params.gradient_weight * (absolute_gradient_difference(first_grey, second_warped, 1, 0) +
                                       absolute_gradient_difference(first_grey, second_warped, 0, 1));
  const int side = 2 * params.window_radius + 1;
  cv::boxFilter(error, error, -1, {side, side}, {-1, -1}, false, cv::BORDER_REPLICATE);
  return error;
}

}  // namespace

cv::Mat windowed_warp_error(const cv::Mat& first, const cv::Mat& second, const cv::Mat& flow,
                            const FlowProposalFusion& params) {
  check(first, second, params);
  return windowed_error(grey_float(first), grey_float(second), flow, params);
}

FusedFlow fuse_flow_proposals(const cv::Mat& first, const cv::Mat& second, std::span<const cv::Mat> proposals,
                              const FlowProposalFusion& params) {
  check(first, second, params);
  if (proposals.empty() || proposals.size() > 255) throw std::invalid_argument("flow proposals: 1 to 255 proposals");
  const cv::Mat first_grey = grey_float(first), second_grey = grey_float(second);
  FusedFlow fused;
  fused.choice = cv::Mat(first.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat least = windowed_error(first_grey, second_grey, proposals[0], params);
  for (std::size_t k = 1; k < proposals.size(); ++k) {
    const cv::Mat error = windowed_error(first_grey, second_grey, proposals[k], params);
    const cv::Mat better = error < least;
    fused.choice.setTo(cv::Scalar(static_cast<double>(k)), better);
    error.copyTo(least, better);
  }
  if (params.median > 1) cv::medianBlur(fused.choice, fused.choice, params.median);
  fused.flow = proposals[0].clone();
  for (std::size_t k = 1; k < proposals.size(); ++k) proposals[k].copyTo(fused.flow, fused.choice == static_cast<double>(k));

  cv::Mat first_u8, second_u8;
  cv::cvtColor(first, first_u8, cv::COLOR_BGR2GRAY);
  cv::cvtColor(second, second_u8, cv::COLOR_BGR2GRAY);
  refine_at_size(first_u8, second_u8, fused.flow, params.refinement);
  return fused;
}

}  // namespace matchboost
