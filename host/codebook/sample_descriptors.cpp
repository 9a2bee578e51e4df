#include "host/codebook/sample_descriptors.hpp"

#include "util/splitmix64.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::codebook {
namespace {

// `count` distinct indices of [0, n) in increasing order (all of them if count >= n):
// the first `count` steps of a Fisher-Yates shuffle.
std::vector<std::size_t> choose_pixels(std::size_t n, std::size_t count, std::uint64_t seed) {
  std::vector<std::size_t> index(n);
  std::iota(index.begin(), index.end(), std::size_t{0});
  if (count >= n) return index;
  SplitMix64 rng(seed);
  for (std::size_t i = 0; i < count; ++i) std::swap(index[i], index[i + static_cast<std::size_t>(rng.below(n - i))]);
  index.resize(count);
  std::sort(index.begin(), index.end());
  return index;
}

void copy_rows(const features::DescriptorImage& image, const std::vector<std::size_t>& pixels, Eigen::MatrixXf& out,
               Eigen::Index first_row) {
  const auto dims = static_cast<std::size_t>(image.dims);
  for (std::size_t r = 0; r < pixels.size(); ++r) {
    const float* d = image.data.data() + pixels[r] * dims;
    const Eigen::Index row = first_row + static_cast<Eigen::Index>(r);
    for (std::size_t k = 0; k < dims; ++k) out(row, static_cast<Eigen::Index>(k)) = d[k];
  }
}

void check_image(const features::DescriptorImage& image) {
  if (image.data.size() != image.pixels() * static_cast<std::size_t>(image.dims))
    throw std::invalid_argument("sample_descriptors: DescriptorImage data size does not match width x height x dims");
}

}  // namespace

Eigen::MatrixXf sample_descriptors(const features::DescriptorImage& image, std::size_t count, std::uint64_t seed) {
  return sample_descriptors(std::span(&image, 1), count, seed);
}

Eigen::MatrixXf sample_descriptors(std::span<const features::DescriptorImage> images, std::size_t count_per_image,
                                   std::uint64_t seed) {
  if (images.empty()) return Eigen::MatrixXf(0, 0);
  std::size_t rows = 0;
  for (const auto& image : images) {
    check_image(image);
    if (image.dims != images[0].dims)
      throw std::invalid_argument("sample_descriptors: images have " + std::to_string(images[0].dims) + " and " +
                                  std::to_string(image.dims) + " dims");
    rows += std::min(count_per_image, image.pixels());
  }
  Eigen::MatrixXf out(static_cast<Eigen::Index>(rows), images[0].dims);
  Eigen::Index first_row = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto pixels = choose_pixels(images[i].pixels(), count_per_image, derive_seed(seed, i));
    copy_rows(images[i], pixels, out, first_row);
    first_row += static_cast<Eigen::Index>(pixels.size());
  }
  return out;
}

}  // namespace matchboost::codebook
