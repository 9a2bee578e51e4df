#include "stack_fixtures.hpp"

#include "host/datasets/synthetic_image.hpp"
#include "kernels_ref/soft_assign.hpp"

#include <opencv2/imgproc.hpp>

namespace matchboost::testing {

cv::Mat textured_image(int width, int height, std::uint64_t seed) { return matchboost::textured_image(width, height, seed); }

StackConfig sampled_config(const cv::Mat& image, int words) {
  StackConfig config;
  const features::DescriptorImage texton = features::texton_responses(image);
  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    const features::DescriptorImage d = bag_descriptor(static_cast<Representation>(bag), image, config.descriptors, texton);
    codebook::Codebook& v = config.codebooks[static_cast<std::size_t>(bag)];
    v = {kBagDescriptorNames[static_cast<std::size_t>(bag)], words, d.dims, {}, 1.0f, {}};
    const std::size_t step = d.pixels() / static_cast<std::size_t>(words);
    for (int w = 0; w < words; ++w) {
      const float* x = d.data.data() + static_cast<std::size_t>(w) * step * static_cast<std::size_t>(d.dims);
      v.centres.insert(v.centres.end(), x, x + d.dims);
    }
    v.sigma = estimate_bandwidth(d.data, d.dims, {words, d.dims, v.centres});
  }
  return config;
}

}  // namespace matchboost::testing
