#pragma once
// Soft assignment of dense descriptors to visual words (van Gemert et al. 2008, "Kernel
// codebooks for scene categorization"), the reference of shaders/stack/soft_assign.comp.
//
// For each pixel: the kNearest words by squared Euclidean distance d², ranked by d²
// with ties going to the lower word index, and weights from a Gaussian kernel on
// distance, w_j = exp(-(d_j² - d_0²) / (2 σ²)), normalised to sum to 1 (subtracting the
// nearest d_0² cancels in the normalisation and keeps exp() in range). Weights are then
// quantized to fixed point with kWeightOne = 256 for "1": q_j = round(256 w_j) for
// j >= 1, and the nearest word takes the remainder, so every pixel contributes exactly
// 256 to its bag of words. With 8-bit-scale weights a box sum of any bag-of-words
// channel is at most 256 x the box's pixel count, exact in int32 for boxes of up to
// 8 million pixels (see shaders/include/box_sum.inc).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

inline constexpr int kNearestWords = 8;         // the paper: "soft weights for 8 nearest visual words"
inline constexpr std::uint32_t kWeightOne = 256;  // fixed-point 1.0 of a soft weight

struct SoftAssignParams {
  // Kernel bandwidth σ in descriptor units; estimate_bandwidth() gives a data-driven
  // value (the median distance of training samples to their nearest word).
  float sigma = 1.0f;
};

// Per pixel, kNearestWords (word, weight) pairs, nearest first:
// words[p * 8 + j], weights[p * 8 + j]; weights of one pixel sum to kWeightOne.
struct SoftAssignment {
  std::size_t pixels = 0;
  std::vector<std::uint32_t> words;
  std::vector<std::uint32_t> weights;
};

// A codebook's centres, row-major words x dims.
struct WordCentres {
  int words = 0;
  int dims = 0;
  std::span<const float> centres;
};

// Throws std::invalid_argument naming the problem: dims mismatch, fewer than
// kNearestWords words, centre count, a partial descriptor, non-finite values, or a
// sigma that is not a positive finite number.
void check_soft_assign_inputs(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                              const SoftAssignParams& params);

// descriptors: pixels x dims, row-major (features::DescriptorImage::data). Throws
// std::invalid_argument as check_soft_assign_inputs does.
SoftAssignment soft_assign_ref(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                               const SoftAssignParams& params);

// The running list of the kNearestWords nearest words of one descriptor, ascending by
// d²: start_nearest empties it (+inf, word 0); offer_word inserts a word if it is
// nearer than the last kept. Offered in ascending word order, ties go to the lower
// index. Shared by every CPU path so that they rank identically.
void start_nearest(std::uint32_t* words, float* d2);
void offer_word(float d, std::uint32_t word, std::uint32_t* words, float* d2);

// Squared distance as both paths compute it: sequentially over dimensions, in float.
float squared_distance(const float* a, const float* b, int dims);

// The normalised (unquantized) kernel weights for squared distances d2[0..7] sorted
// ascending; they sum to 1 up to rounding.
void kernel_weights(const float* d2, float sigma, float* weights);

// Fixed-point weights from normalised ones, as described above.
void quantize_weights(const float* weights, std::uint32_t* quantized);

// σ for a codebook: the median distance from the given samples to their nearest word.
float estimate_bandwidth(std::span<const float> samples, int dims, const WordCentres& codebook);

}  // namespace matchboost
