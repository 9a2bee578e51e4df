#include "kernels_ref/permutohedral.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

// Scaled features stay below this, so lattice coordinates (at most ~ (d+1) x 14 x the
// largest feature, summed over d dimensions) stay well inside int32.
constexpr float kMaxFeature = 1.0e6f;
// Channels filtered together: bounds the lattice's memory to lattice_points x 64 floats
// whatever the caller's channel count.
constexpr int kChannelBlock = 64;

using Key = std::array<std::int32_t, PermutohedralLattice::kMaxDims>;

// Open addressing over 64-bit hashes of the d coordinates; lattice point indices in
// insertion order.
class KeyTable {
 public:
  KeyTable(int dims, std::size_t expected) : dims_(dims) {
    std::size_t capacity = 64;
    while (capacity < 2 * expected) capacity *= 2;
    slots_.assign(capacity, -1);
  }

  std::int32_t find(const Key& key) const {
    for (std::size_t s = hash(key) & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      const std::int32_t index = slots_[s];
      if (index < 0 || equal(index, key)) return index;
    }
  }

  std::int32_t insert(const Key& key) {
    if (2 * (size() + 1) > slots_.size()) grow();
    std::size_t s = hash(key) & (slots_.size() - 1);
    for (; slots_[s] >= 0; s = (s + 1) & (slots_.size() - 1))
      if (equal(slots_[s], key)) return slots_[s];
    const auto index = static_cast<std::int32_t>(size());
    slots_[s] = index;
    keys_.insert(keys_.end(), key.begin(), key.begin() + dims_);
    return index;
  }

  std::size_t size() const { return keys_.size() / static_cast<std::size_t>(dims_); }
  Key key(std::size_t index) const {
    Key k{};
    std::copy_n(keys_.begin() + static_cast<std::ptrdiff_t>(index * static_cast<std::size_t>(dims_)), dims_, k.begin());
    return k;
  }

 private:
  std::uint64_t hash(const Key& key) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < dims_; ++i) {
      h ^= static_cast<std::uint32_t>(key[static_cast<std::size_t>(i)]);
      h *= 0xFF51AFD7ED558CCDull;
      h ^= h >> 32;
    }
    return h;
  }
  bool equal(std::int32_t index, const Key& key) const {
    return std::equal(key.begin(), key.begin() + dims_,
                      keys_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(index) * static_cast<std::size_t>(dims_)));
  }
  void grow() {
    std::vector<std::int32_t> old = std::move(slots_);
    slots_.assign(old.size() * 2, -1);
    for (std::size_t index = 0; index < size(); ++index) {
      std::size_t s = hash(key(index)) & (slots_.size() - 1);
      while (slots_[s] >= 0) s = (s + 1) & (slots_.size() - 1);
      slots_[s] = static_cast<std::int32_t>(index);
    }
  }

  int dims_;
  std::vector<std::int32_t> slots_;
  std::vector<std::int32_t> keys_;
};

}  // namespace

PermutohedralLattice::PermutohedralLattice(std::span<const float> features, int dims) : dims_(dims) {
  if (dims < 1 || dims > kMaxDims)
    throw std::invalid_argument("permutohedral lattice: " + std::to_string(dims) + " dimensions, expected 1.." +
                                std::to_string(kMaxDims));
  if (features.size() % static_cast<std::size_t>(dims) != 0)
    throw std::invalid_argument("permutohedral lattice: feature data is not a whole number of points");
  for (const float f : features)
    if (!std::isfinite(f) || std::abs(f) > kMaxFeature)
      throw std::invalid_argument("permutohedral lattice: a feature is non-finite or beyond +-1e6 kernel widths");
  points_ = features.size() / static_cast<std::size_t>(dims);
  build(features);
  const std::vector<float> ones(points_, 1.0f);
  normaliser_.resize(points_);
  filter(ones, 1, normaliser_);
}

void PermutohedralLattice::build(std::span<const float> features) {
  const int d = dims_, d1 = dims_ + 1;
  const auto ud1 = static_cast<std::size_t>(d1);
  // Adams et al.'s embedding: scale_i = sqrt(2/3) (d+1) / sqrt((i+1)(i+2)) makes the
  // [1 2 1] blur along the d+1 directions approximate a unit-variance Gaussian.
  std::array<double, kMaxDims> scale{};
  const double inv_std = std::sqrt(2.0 / 3.0) * d1;
  for (int i = 0; i < d; ++i) scale[static_cast<std::size_t>(i)] = inv_std / std::sqrt((i + 1.0) * (i + 2.0));

  KeyTable table(d, points_ * ud1 / 4 + 1);
  vertices_.resize(points_ * ud1);
  weights_.resize(points_ * ud1);
  std::array<double, kMaxDims + 1> elevated{}, barycentric{};
  std::array<long long, kMaxDims + 1> rem0{};
  std::array<int, kMaxDims + 1> rank{};
  Key key{};
  for (std::size_t k = 0; k < points_; ++k) {
    const float* f = features.data() + k * static_cast<std::size_t>(d);
    // Elevate onto H_d: z = E f with E's columns orthogonal, summing to zero.
    double sum_scaled = 0.0;
    for (int i = d; i >= 1; --i) {
      const double cf = f[i - 1] * scale[static_cast<std::size_t>(i - 1)];
      elevated[static_cast<std::size_t>(i)] = sum_scaled - i * cf;
      sum_scaled += cf;
    }
    elevated[0] = sum_scaled;
    // The nearest remainder-0 lattice point, by rounding each coordinate to a multiple
    // of d+1; its coordinate sum (in units of d+1) says how far off H_d it landed.
    long long sum = 0;
    for (std::size_t i = 0; i < ud1; ++i) {
      const auto rounded = static_cast<long long>(std::round(elevated[i] / d1));
      rem0[i] = rounded * d1;
      sum += rounded;
    }
    // Rank of each coordinate's residual (the permutation that names the simplex).
    std::fill(rank.begin(), rank.end(), 0);
    for (std::size_t i = 0; i < ud1; ++i)
      for (std::size_t j = i + 1; j < ud1; ++j)
        if (elevated[i] - static_cast<double>(rem0[i]) < elevated[j] - static_cast<double>(rem0[j])) ++rank[i];
        else ++rank[j];
    // Back onto the hyperplane: shift ranks by the sum, wrapping coordinates that overflow.
    for (std::size_t i = 0; i < ud1; ++i) {
      rank[i] += static_cast<int>(sum);
      if (rank[i] < 0) {
        rank[i] += d1;
        rem0[i] += d1;
      } else if (rank[i] > d) {
        rank[i] -= d1;
        rem0[i] -= d1;
      }
    }
    // Barycentric coordinates within the simplex.
    std::fill(barycentric.begin(), barycentric.end(), 0.0);
    for (std::size_t i = 0; i < ud1; ++i) {
      const double v = (elevated[i] - static_cast<double>(rem0[i])) / d1;
      barycentric[static_cast<std::size_t>(d - rank[i])] += v;
      barycentric[static_cast<std::size_t>(d - rank[i] + 1)] -= v;
    }
    barycentric[0] += 1.0 + barycentric[ud1];
    // The simplex's vertices: rem0 plus the canonical simplex's vertex `r`, permuted.
    for (int r = 0; r <= d; ++r) {
      for (std::size_t i = 0; i < static_cast<std::size_t>(d); ++i)
        key[i] = static_cast<std::int32_t>(rem0[i] + (rank[i] <= d - r ? r : r - d1));
      vertices_[k * ud1 + static_cast<std::size_t>(r)] = table.insert(key);
      weights_[k * ud1 + static_cast<std::size_t>(r)] = static_cast<float>(barycentric[static_cast<std::size_t>(r)]);
    }
  }
  lattice_points_ = table.size();

  // Blur neighbours along direction j: the key ± (1, ..., 1, -d at j, 1, ..., 1) (for j = d
  // the hidden (d+1)-th coordinate takes the -d, so all stored coordinates move by 1).
  neighbours_.assign(lattice_points_ * ud1 * 2, -1);
  parallel_for(0, static_cast<std::ptrdiff_t>(lattice_points_), [&](std::ptrdiff_t m) {
    const Key centre = table.key(static_cast<std::size_t>(m));
    for (int j = 0; j <= d; ++j) {
      Key up = centre, down = centre;
      for (std::size_t i = 0; i < static_cast<std::size_t>(d); ++i) {
        up[i] += 1;
        down[i] -= 1;
      }
      if (j < d) {
        up[static_cast<std::size_t>(j)] = centre[static_cast<std::size_t>(j)] - d;
        down[static_cast<std::size_t>(j)] = centre[static_cast<std::size_t>(j)] + d;
      }
      const std::size_t at = (static_cast<std::size_t>(m) * ud1 + static_cast<std::size_t>(j)) * 2;
      neighbours_[at] = table.find(up);
      neighbours_[at + 1] = table.find(down);
    }
  });

  // Splat lists: each lattice point's (point, slot) contributions, in point order.
  splat_begin_.assign(lattice_points_ + 1, 0);
  for (const std::int32_t v : vertices_) ++splat_begin_[static_cast<std::size_t>(v) + 1];
  for (std::size_t m = 0; m < lattice_points_; ++m) splat_begin_[m + 1] += splat_begin_[m];
  splat_entries_.resize(vertices_.size());
  std::vector<std::int32_t> fill(splat_begin_.begin(), splat_begin_.end() - 1);
  for (std::size_t e = 0; e < vertices_.size(); ++e)
    splat_entries_[static_cast<std::size_t>(fill[static_cast<std::size_t>(vertices_[e])]++)] = static_cast<std::int32_t>(e);
}

void PermutohedralLattice::splat(std::span<const float> in, int channels, int first, int count,
                                 std::vector<float>& lattice) const {
  const auto ud1 = static_cast<std::size_t>(dims_ + 1), uc = static_cast<std::size_t>(channels);
  const auto ucount = static_cast<std::size_t>(count);
  lattice.resize(lattice_points_ * ucount);
  parallel_for(0, static_cast<std::ptrdiff_t>(lattice_points_), [&](std::ptrdiff_t pm) {
    const auto m = static_cast<std::size_t>(pm);
    float* out = lattice.data() + m * ucount;
    std::fill_n(out, ucount, 0.0f);
    for (auto e = static_cast<std::size_t>(splat_begin_[m]); e < static_cast<std::size_t>(splat_begin_[m + 1]); ++e) {
      const auto entry = static_cast<std::size_t>(splat_entries_[e]);
      const float w = weights_[entry];
      const float* value = in.data() + (entry / ud1) * uc + static_cast<std::size_t>(first);
      for (std::size_t c = 0; c < ucount; ++c) out[c] += w * value[c];
    }
  });
}

void PermutohedralLattice::blur(int count, std::vector<float>& lattice, std::vector<float>& scratch) const {
  const auto ud1 = static_cast<std::size_t>(dims_ + 1), ucount = static_cast<std::size_t>(count);
  scratch.resize(lattice.size());
  const std::vector<float> absent(ucount, 0.0f);  // a missing neighbour's values
  for (std::size_t j = 0; j < ud1; ++j) {
    parallel_for(0, static_cast<std::ptrdiff_t>(lattice_points_), [&](std::ptrdiff_t pm) {
      const auto m = static_cast<std::size_t>(pm);
      const std::int32_t up = neighbours_[(m * ud1 + j) * 2], down = neighbours_[(m * ud1 + j) * 2 + 1];
      const float* centre = lattice.data() + m * ucount;
      const float* a = up >= 0 ? lattice.data() + static_cast<std::size_t>(up) * ucount : absent.data();
      const float* b = down >= 0 ? lattice.data() + static_cast<std::size_t>(down) * ucount : absent.data();
      float* out = scratch.data() + m * ucount;
      for (std::size_t c = 0; c < ucount; ++c) out[c] = 0.5f * centre[c] + 0.25f * (a[c] + b[c]);
    });
    std::swap(lattice, scratch);
  }
}

void PermutohedralLattice::slice(const std::vector<float>& lattice, int channels, int first, int count, bool normalise,
                                 std::span<float> out) const {
  const auto ud1 = static_cast<std::size_t>(dims_ + 1), uc = static_cast<std::size_t>(channels);
  const auto ucount = static_cast<std::size_t>(count);
  parallel_for(0, static_cast<std::ptrdiff_t>(points_), [&](std::ptrdiff_t pk) {
    const auto k = static_cast<std::size_t>(pk);
    float* o = out.data() + k * uc + static_cast<std::size_t>(first);
    std::fill_n(o, ucount, 0.0f);
    for (std::size_t r = 0; r < ud1; ++r) {
      const float w = weights_[k * ud1 + r];
      const float* v = lattice.data() + static_cast<std::size_t>(vertices_[k * ud1 + r]) * ucount;
      for (std::size_t c = 0; c < ucount; ++c) o[c] += w * v[c];
    }
    if (normalise)
      for (std::size_t c = 0; c < ucount; ++c) o[c] /= normaliser_[k];
  });
}

void PermutohedralLattice::filter(std::span<const float> in, int channels, std::span<float> out) const {
  LatticeScratch scratch;
  filter(in, channels, out, scratch);
}

void PermutohedralLattice::filter(std::span<const float> in, int channels, std::span<float> out,
                                  LatticeScratch& scratch) const {
  filter_blocks(in, channels, out, scratch, false);
}

void PermutohedralLattice::filter_blocks(std::span<const float> in, int channels, std::span<float> out,
                                         LatticeScratch& scratch, bool normalise) const {
  const std::size_t expected = points_ * static_cast<std::size_t>(std::max(channels, 0));
  if (channels < 1 || in.size() != expected || out.size() != expected)
    throw std::invalid_argument("permutohedral lattice: filter expects " + std::to_string(points_) + " points x " +
                                std::to_string(channels) + " channels in and out");
  for (int first = 0; first < channels; first += kChannelBlock) {
    const int count = std::min(kChannelBlock, channels - first);
    splat(in, channels, first, count, scratch.values);
    blur(count, scratch.values, scratch.blurred);
    slice(scratch.values, channels, first, count, normalise, out);
  }
}

void PermutohedralLattice::filter_normalised(std::span<const float> in, int channels, std::span<float> out) const {
  LatticeScratch scratch;
  filter_normalised(in, channels, out, scratch);
}

void PermutohedralLattice::filter_normalised(std::span<const float> in, int channels, std::span<float> out,
                                             LatticeScratch& scratch) const {
  filter_blocks(in, channels, out, scratch, true);
}

void gaussian_filter_brute_force(std::span<const float> features, int dims, std::span<const float> in, int channels,
                                 std::span<float> out) {
  const auto ud = static_cast<std::size_t>(dims), uc = static_cast<std::size_t>(channels);
  const std::size_t n = features.size() / ud;
  parallel_for(0, static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t pi) {
    const auto i = static_cast<std::size_t>(pi);
    std::vector<double> sum(uc, 0.0);
    double norm = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      double d2 = 0.0;
      for (std::size_t a = 0; a < ud; ++a) {
        const double diff = static_cast<double>(features[i * ud + a]) - features[j * ud + a];
        d2 += diff * diff;
      }
      const double k = std::exp(-0.5 * d2);
      norm += k;
      for (std::size_t c = 0; c < uc; ++c) sum[c] += k * in[j * uc + c];
    }
    for (std::size_t c = 0; c < uc; ++c) out[i * uc + c] = static_cast<float>(sum[c] / norm);
  });
}

}  // namespace matchboost
