#pragma once
// Inputs for tests of the representation stack and what builds on it.

#include "host/stack/representation_stack.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace matchboost::testing {

// Smoothed colour noise: texture at several scales, so every descriptor varies.
cv::Mat textured_image(int width, int height, std::uint64_t seed);

// Vocabularies of `words` words drawn from the image's own descriptors (evenly spaced
// pixels), so soft assignment sees realistic distances without training.
StackConfig sampled_config(const cv::Mat& image, int words);

}  // namespace matchboost::testing
