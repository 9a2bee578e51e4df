#pragma once
// The pseudo-random generator of codebook training (k-means++ seeding, descriptor
// sampling). Self-contained on purpose: the standard distributions
// (std::uniform_real_distribution, ...) are implementation-defined, so with them the
// same seed would give different codebooks with different standard libraries. Every
// value drawn here is a fixed function of the seed on every platform.

#include <cstdint>

namespace matchboost::codebook {

// SplitMix64 (Steele, Lea, Flood: "Fast splittable pseudorandom number generators",
// 2014): a 64-bit counter passed through a bijective mixing function.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1): the top 53 bits as the mantissa of a double, so every value is
  // a multiple of 2^-53 and 1.0 is never returned.
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Uniform in [0, n) for n >= 1, without modulo bias: draws falling in the incomplete
  // last copy of [0, n) within [0, 2^64) are rejected (fewer than half of all draws).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t rejected = (0 - n) % n;  // 2^64 mod n
    for (;;) {
      const std::uint64_t r = next();
      if (r >= rejected) return r % n;
    }
  }

 private:
  std::uint64_t state_;
};

// An independent stream per item (image, ...) from one seed: the seed and item index
// pass through SplitMix64's mixer so neighbouring streams are unrelated.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t item) {
  SplitMix64 mix(seed ^ (item * 0xD1B54A32D192ED03ull));
  mix.next();
  return mix.next();
}

}  // namespace matchboost::codebook
