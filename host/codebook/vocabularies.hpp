#pragma once
// Training the four bag-of-words vocabularies (texton, dense SIFT, local ternary
// patterns, self-similarity) from images: descriptors sampled from every image, k-means
// per descriptor, and each vocabulary's soft-assignment kernel width estimated on
// separately drawn samples. Shared by `matchboost codebooks` and `matchboost train`.
#include "host/codebook/codebook.hpp"
#include "host/codebook/kmeans.hpp"
#include "host/stack/representation_stack.hpp"

#include <opencv2/core.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace matchboost::codebook {

struct VocabularyParams {
  int words = 512;               // per descriptor (the paper: 512); at least 8
  int samples_per_image = 3000;  // descriptors sampled per image and descriptor type
  int bandwidth_samples = 20000; // held-out samples over all images, per kernel width
  int max_iterations = 100;      // k-means cap
  DescriptorParams descriptors;
};

struct VocabularyReport {
  std::string descriptor;
  long long samples = 0;
  int dims = 0, iterations = 0;
  KMeansStop stopped = KMeansStop::max_iterations;
  double inertia = 0.0, sigma = 0.0, seconds = 0.0;
};

// image_at(i) for i in [0, images) gives 8-bit BGR images (read one at a time: whole
// descriptor images of a training set do not fit in memory). on_image(done, total)
// reports progress. Vocabularies in kBagDescriptorNames order.
std::vector<Codebook> train_vocabularies(std::size_t images, const std::function<cv::Mat(std::size_t)>& image_at,
                                         const VocabularyParams& params,
                                         const std::function<void(std::size_t, std::size_t)>& on_image = {},
                                         std::vector<VocabularyReport>* reports = nullptr);

}  // namespace matchboost::codebook
