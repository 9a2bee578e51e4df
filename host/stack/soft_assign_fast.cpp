#include "host/stack/soft_assign_fast.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <cstring>

namespace matchboost {

namespace {

constexpr std::size_t kLaneCount = BlockedCentres::kWordLanes;
constexpr int kBlocksInFlight = 4;  // independent accumulator chains: hides the add latency

using f32x8 = float __attribute__((vector_size(kLaneCount * sizeof(float))));

// Squared distances of descriptor x to the words of `count` consecutive blocks starting
// at `first`, written to d (count * kLaneCount floats). Per lane: the reference's loop.
template <std::size_t Count>
[[gnu::always_inline]] inline void block_distances(const float* x, const BlockedCentres& c, int first, float* d) {
  f32x8 sum[Count];
  for (std::size_t k = 0; k < Count; ++k) sum[k] = f32x8{};
  const std::size_t stride = static_cast<std::size_t>(c.dims) * kLaneCount;
  const float* base = c.values.data() + static_cast<std::size_t>(first) * stride;
  for (int i = 0; i < c.dims; ++i) {
    const float xi = x[i];
    const f32x8 v = {xi, xi, xi, xi, xi, xi, xi, xi};
    for (std::size_t k = 0; k < Count; ++k) {
      f32x8 centre;
      std::memcpy(&centre, base + k * stride + static_cast<std::size_t>(i) * kLaneCount, sizeof centre);
      const f32x8 diff = v - centre;
      sum[k] += diff * diff;
    }
  }
  for (std::size_t k = 0; k < Count; ++k) std::memcpy(d + k * kLaneCount, &sum[k], sizeof sum[k]);
}

[[gnu::always_inline]] inline void all_distances(const float* x, const BlockedCentres& c, float* d) {
  int b = 0;
  for (; b + kBlocksInFlight <= c.blocks; b += kBlocksInFlight)
    block_distances<static_cast<std::size_t>(kBlocksInFlight)>(x, c, b, d + static_cast<std::size_t>(b) * kLaneCount);
  for (; b < c.blocks; ++b) block_distances<1>(x, c, b, d + static_cast<std::size_t>(b) * kLaneCount);
}

[[gnu::target("avx2")]] void all_distances_avx2(const float* x, const BlockedCentres& c, float* d) {
  all_distances(x, c, d);
}
void all_distances_baseline(const float* x, const BlockedCentres& c, float* d) { all_distances(x, c, d); }

}  // namespace

BlockedCentres::BlockedCentres(const WordCentres& codebook)
    : words(codebook.words), dims(codebook.dims), blocks((codebook.words + kWordLanes - 1) / kWordLanes) {
  values.assign(static_cast<std::size_t>(blocks) * static_cast<std::size_t>(dims) * kWordLanes, 0.0f);
  for (int w = 0; w < words; ++w)
    for (int i = 0; i < dims; ++i)
      values[(static_cast<std::size_t>(w / kWordLanes) * static_cast<std::size_t>(dims) + static_cast<std::size_t>(i)) *
                 kWordLanes +
             static_cast<std::size_t>(w % kWordLanes)] =
          codebook.centres[static_cast<std::size_t>(w) * static_cast<std::size_t>(dims) + static_cast<std::size_t>(i)];
}

SoftAssignment soft_assign_fast(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                                const SoftAssignParams& params, FastCpuKernel kernel) {
  check_soft_assign_inputs(descriptors, dims, codebook, params);
  const BlockedCentres centres(codebook);
  const bool avx2 = use_avx2(kernel);
  SoftAssignment out;
  out.pixels = descriptors.size() / static_cast<std::size_t>(dims);
  out.words.resize(out.pixels * kNearestWords);
  out.weights.resize(out.pixels * kNearestWords);
  // Pixels are independent; each worker takes a contiguous range and keeps one buffer.
  const auto pixels = static_cast<std::ptrdiff_t>(out.pixels);
  const auto workers = static_cast<std::ptrdiff_t>(std::max<unsigned>(1, worker_count()));
  parallel_for(0, workers, [&](std::ptrdiff_t worker) {
    std::vector<float> distances(static_cast<std::size_t>(centres.blocks) * kLaneCount);
    for (std::ptrdiff_t i = pixels * worker / workers; i < pixels * (worker + 1) / workers; ++i) {
      const auto p = static_cast<std::size_t>(i);
      const float* x = descriptors.data() + p * static_cast<std::size_t>(dims);
      if (avx2)
        all_distances_avx2(x, centres, distances.data());
      else
        all_distances_baseline(x, centres, distances.data());
      std::uint32_t* words = &out.words[p * kNearestWords];
      float d2[kNearestWords], w[kNearestWords];
      start_nearest(words, d2);
      for (int word = 0; word < centres.words; ++word)
        offer_word(distances[static_cast<std::size_t>(word)], static_cast<std::uint32_t>(word), words, d2);
      kernel_weights(d2, params.sigma, w);
      quantize_weights(w, &out.weights[p * kNearestWords]);
    }
  });
  return out;
}

}  // namespace matchboost
