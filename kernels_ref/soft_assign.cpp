#include "kernels_ref/soft_assign.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace matchboost {

void check_soft_assign_inputs(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                              const SoftAssignParams& params) {
  if (!std::isfinite(params.sigma) || !(params.sigma > 0.0f))
    throw std::invalid_argument("soft assignment: sigma must be a positive finite number, got " + std::to_string(params.sigma));
  if (dims < 1 || codebook.dims != dims)
    throw std::invalid_argument("soft assignment: descriptors have " + std::to_string(dims) +
                                " dims, the codebook " + std::to_string(codebook.dims));
  if (codebook.words < kNearestWords)
    throw std::invalid_argument("soft assignment: the codebook has " + std::to_string(codebook.words) +
                                " words, fewer than the " + std::to_string(kNearestWords) + " nearest taken");
  if (codebook.centres.size() != static_cast<std::size_t>(codebook.words) * static_cast<std::size_t>(dims))
    throw std::invalid_argument("soft assignment: codebook centre count does not match words x dims");
  if (descriptors.size() % static_cast<std::size_t>(dims) != 0)
    throw std::invalid_argument("soft assignment: descriptor data is not a whole number of descriptors");
  // A NaN distance never ranks, so a non-finite value would silently land on word 0.
  const auto non_finite = [](std::span<const float> v) {
    return std::find_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }) != v.end();
  };
  if (non_finite(codebook.centres)) throw std::invalid_argument("soft assignment: the codebook has non-finite centres");
  if (non_finite(descriptors)) throw std::invalid_argument("soft assignment: a descriptor has non-finite values");
}

namespace {

// The kNearestWords nearest words of one descriptor, ascending by d² (ties: lower index).
void nearest_words(const float* x, int dims, const WordCentres& codebook, std::uint32_t* words, float* d2) {
  start_nearest(words, d2);
  for (int w = 0; w < codebook.words; ++w)
    offer_word(squared_distance(x, codebook.centres.data() + static_cast<std::size_t>(w) * static_cast<std::size_t>(dims), dims),
               static_cast<std::uint32_t>(w), words, d2);
}

}  // namespace

void start_nearest(std::uint32_t* words, float* d2) {
  std::fill(d2, d2 + kNearestWords, INFINITY);
  std::fill(words, words + kNearestWords, 0u);
}

void offer_word(float d, std::uint32_t word, std::uint32_t* words, float* d2) {
  if (!(d < d2[kNearestWords - 1])) return;
  int j = kNearestWords - 1;
  for (; j > 0 && d < d2[j - 1]; --j) {
    d2[j] = d2[j - 1];
    words[j] = words[j - 1];
  }
  d2[j] = d;
  words[j] = word;
}

float squared_distance(const float* a, const float* b, int dims) {
  float sum = 0.0f;
  for (int i = 0; i < dims; ++i) {
    const float diff = a[i] - b[i];
    sum += diff * diff;
  }
  return sum;
}

void kernel_weights(const float* d2, float sigma, float* weights) {
  const float inv_two_sigma2 = 1.0f / (2.0f * sigma * sigma);
  float total = 0.0f;
  for (int j = 0; j < kNearestWords; ++j) {
    weights[j] = std::exp(-(d2[j] - d2[0]) * inv_two_sigma2);
    total += weights[j];
  }
  for (int j = 0; j < kNearestWords; ++j) weights[j] /= total;
}

void quantize_weights(const float* weights, std::uint32_t* quantized) {
  std::uint32_t rest = kWeightOne;
  for (int j = 1; j < kNearestWords; ++j) {
    quantized[j] = static_cast<std::uint32_t>(std::floor(weights[j] * static_cast<float>(kWeightOne) + 0.5f));
    rest -= quantized[j];
  }
  quantized[0] = rest;
}

SoftAssignment soft_assign_ref(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                               const SoftAssignParams& params) {
  check_soft_assign_inputs(descriptors, dims, codebook, params);
  SoftAssignment out;
  out.pixels = descriptors.size() / static_cast<std::size_t>(dims);
  out.words.resize(out.pixels * kNearestWords);
  out.weights.resize(out.pixels * kNearestWords);
  // Pixels are independent, so threads change nothing but the time.
  parallel_for(0, static_cast<std::ptrdiff_t>(out.pixels), [&](std::ptrdiff_t i) {
    const auto p = static_cast<std::size_t>(i);
    float d2[kNearestWords], w[kNearestWords];
    nearest_words(descriptors.data() + p * static_cast<std::size_t>(dims), dims, codebook, &out.words[p * kNearestWords], d2);
    kernel_weights(d2, params.sigma, w);
    quantize_weights(w, &out.weights[p * kNearestWords]);
  });
  return out;
}

float estimate_bandwidth(std::span<const float> samples, int dims, const WordCentres& codebook) {
  check_soft_assign_inputs(samples, dims, codebook, SoftAssignParams{});
  const std::size_t n = samples.size() / static_cast<std::size_t>(dims);
  if (n == 0) throw std::invalid_argument("estimate_bandwidth: no samples");
  std::vector<float> nearest(n);
  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t i) {
    const auto k = static_cast<std::size_t>(i);
    std::uint32_t words[kNearestWords];
    float d2[kNearestWords];
    nearest_words(samples.data() + k * static_cast<std::size_t>(dims), dims, codebook, words, d2);
    nearest[k] = std::sqrt(d2[0]);
  });
  std::nth_element(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(n / 2), nearest.end());
  const float median = nearest[n / 2];
  return median > 0.0f ? median : 1.0f;  // all samples on a word: any σ gives the same ranking
}

}  // namespace matchboost
