#include "host/datasets/synthetic_image.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace matchboost {

cv::Mat textured_image(int width, int height, std::uint64_t seed) {
  if (width < 1 || height < 1) throw std::invalid_argument("textured_image: the size must be positive");
  cv::Mat noise(height, width, CV_8UC3);
  cv::RNG random(seed);  // a generator of its own: cv::theRNG() is shared by threads
  random.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 1.5);
  return smooth;
}

std::pair<cv::Mat, cv::Mat> synthetic_stereo_pair(int width, int height, int shift, std::uint64_t seed) {
  if (shift < 0 || shift >= width) throw std::invalid_argument("synthetic_stereo_pair: shift outside [0, width)");
  const cv::Mat left = textured_image(width, height, seed);
  cv::Mat right;
  cv::copyMakeBorder(left(cv::Rect(shift, 0, width - shift, height)), right, 0, 0, 0, shift, cv::BORDER_REFLECT);
  return {left, right};
}

}  // namespace matchboost
