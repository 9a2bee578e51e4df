#pragma once
// The permutohedral lattice (Adams, Baek & Davis, "Fast high-dimensional filtering using
// the permutohedral lattice", Eurographics 2010): approximate Gaussian filtering of
// values carried by points in d dimensions in O(n d²) instead of O(n²).
//
// Points are embedded in the hyperplane H_d = {z in R^(d+1) : sum z = 0}, tiled by the
// permutohedral lattice A*_d. Each point lies in one simplex of the lattice; its value is
// splatted onto the simplex's d+1 vertices with barycentric weights, the lattice values
// are blurred with [1 2 1]/4 along each of the d+1 lattice directions in turn, and each
// point reads back (slices) the barycentric combination of its vertices. With Adams et
// al.'s scaling of the embedding, splat-blur-slice approximates the Gaussian
// exp(-|f_i - f_j|² / 2) of the (already σ-divided) features, up to a global factor and
// a position-dependent distortion (the kernel is not exactly Gaussian nor shift
// invariant); dividing by the filtered constant 1 (filter_normalised) cancels the
// factor and most of the distortion.
//
// Lattice keys are d int32 coordinates (the (d+1)-th is minus their sum) hashed to 64
// bits, so there is no key overflow for any image size and kernel width whose scaled
// features fit comfortably in int32 (|f| < 10^8 / (d+1)). Construction is sequential, so
// the numbering of lattice points is a fixed function of the input; splatting gathers, for
// every lattice point, its contributions in increasing point order (the sort-by-key
// formulation the device path mirrors), so every result is deterministic.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

// The lattice-sized buffers of PermutohedralLattice::filter. A caller that filters
// repeatedly (the mean-field iterations) keeps one, so that a call neither allocates nor
// faults in fresh pages (measured: about half the reference CRF's time went to that).
struct LatticeScratch {
  std::vector<float> values, blurred;
};

class PermutohedralLattice {
 public:
  // features: points x dims, row-major, each coordinate already divided by its kernel
  // width. Throws std::invalid_argument for dims outside [1, kMaxDims], a partial point,
  // non-finite or oversized features.
  PermutohedralLattice(std::span<const float> features, int dims);

  static constexpr int kMaxDims = 16;

  int dims() const { return dims_; }
  std::size_t points() const { return points_; }
  std::size_t lattice_points() const { return lattice_points_; }

  // Unnormalised: out[i * channels + c] ≈ α Σ_j exp(-|f_i - f_j|²/2) in[j * channels + c]
  // for an unknown α. in and out: points x channels (they may not alias).
  void filter(std::span<const float> in, int channels, std::span<float> out) const;
  void filter(std::span<const float> in, int channels, std::span<float> out, LatticeScratch& scratch) const;
  // filter(in) divided per point by filter(1): the kernel-weighted mean of the values,
  // Σ_j k_ij v_j / Σ_j k_ij, the point itself included.
  void filter_normalised(std::span<const float> in, int channels, std::span<float> out) const;
  void filter_normalised(std::span<const float> in, int channels, std::span<float> out, LatticeScratch& scratch) const;

  // The structure, for the device path: per point its d+1 vertices (lattice point
  // indices) and barycentric weights, points x (d+1); per lattice point and direction
  // the two blur neighbours (-1 where absent), lattice_points x (d+1) x 2; per lattice
  // point the splat contributions (point index, vertex slot) in increasing point order,
  // CSR by splat_begin (lattice_points + 1 entries).
  std::span<const std::int32_t> vertices() const { return vertices_; }
  std::span<const float> weights() const { return weights_; }
  std::span<const std::int32_t> neighbours() const { return neighbours_; }
  std::span<const std::int32_t> splat_begin() const { return splat_begin_; }
  std::span<const std::int32_t> splat_entries() const { return splat_entries_; }  // point * (d+1) + slot
  std::span<const float> normaliser() const { return normaliser_; }                // filter(1) per point

 private:
  void build(std::span<const float> features);
  void splat(std::span<const float> in, int channels, int first, int count, std::vector<float>& lattice) const;
  void blur(int count, std::vector<float>& lattice, std::vector<float>& scratch) const;
  // normalise: each point's values divided by normaliser() as they are sliced.
  void slice(const std::vector<float>& lattice, int channels, int first, int count, bool normalise,
             std::span<float> out) const;
  void filter_blocks(std::span<const float> in, int channels, std::span<float> out, LatticeScratch& scratch,
                     bool normalise) const;

  int dims_ = 0;
  std::size_t points_ = 0, lattice_points_ = 0;
  std::vector<std::int32_t> vertices_;
  std::vector<float> weights_;
  std::vector<std::int32_t> neighbours_;
  std::vector<std::int32_t> splat_begin_, splat_entries_;
  std::vector<float> normaliser_;
};

// The exact filter the lattice approximates, O(n²): out[i] = Σ_j k_ij in[j] / Σ_j k_ij with
// k_ij = exp(-|f_i - f_j|²/2), the test oracle of filter_normalised.
void gaussian_filter_brute_force(std::span<const float> features, int dims, std::span<const float> in, int channels,
                                 std::span<float> out);

}  // namespace matchboost
