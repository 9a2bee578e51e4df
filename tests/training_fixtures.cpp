#include "training_fixtures.hpp"

#include "stack_fixtures.hpp"

#include <limits>
#include <string>

namespace matchboost::testing {

datasets::GroundTruthPair shifted_pair(int width, int height, int d, std::uint64_t seed) {
  const cv::Mat wide = textured_image(width + d, height, seed);
  datasets::GroundTruthPair p;
  p.name = "shift" + std::to_string(d) + "_" + std::to_string(seed);
  p.first = wide(cv::Rect(0, 0, width, height)).clone();
  p.second = wide(cv::Rect(d, 0, width, height)).clone();
  p.disparity = cv::Mat(height, width, CV_32FC1, cv::Scalar(static_cast<float>(d)));
  p.disparity.colRange(0, d).setTo(std::numeric_limits<float>::quiet_NaN());
  return p;
}

TinyTraining::TinyTraining() {
  for (int k = 0; k < 3; ++k) pairs.push_back(shifted_pair(72, 48, 3 + 2 * k, 100 + static_cast<std::uint64_t>(k)));
  const StackConfig stack = sampled_config(pairs[0].first, 8);
  codebooks.assign(stack.codebooks.begin(), stack.codebooks.end());
  config.sampling.positives_per_pair = 300;
  config.sampling.negatives_per_positive = 8;
  config.boost.rounds = 24;
  config.boost.dimensions_per_round = 8;
  config.rectangles.rectangles_per_representation = 40;
  config.rectangles.max_offset_cells = 3;
  config.rectangles.max_size_cells = 3;
  config.rectangles.max_offset_pixels = 8;
  config.rectangles.max_size_pixels = 8;
  config.data = "synthetic";
}

}  // namespace matchboost::testing
