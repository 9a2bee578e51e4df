#pragma once
// Mean-field inference in the paper's fully connected CRF (Krähenbühl & Koltun, NIPS 2011;
// paper sec. "Regularization"), the reference of the device's mean-field kernels.
//
// Energy, for labels l (disparities) on pixels i:
//   E = Σ_i U_i(l_i) + w Σ_i Σ_j k̂_ij (1 - μ_ij(l_i, l_j)),
//   k_ij = exp(-|C_i - C_j|²/2σ_app² - |x_i - x_j|²/2σ_loc²),  k̂_ij = k_ij / Σ_j' k_ij',
//   μ_ij(l, l') = exp(-(l' - l - p_i·(x_j - x_i))²/2σ_pln²)    (p_i = 0 without planarity).
// 1 - μ is the paper's ψ up to a label-independent constant (the same mean-field
// updates): a pair costs nothing when j's label lies on i's local plane and w k̂_ij when
// it is far from it. As in Krähenbühl & Koltun's implementation the kernel is normalised
// per pixel (k̂; the lattice's filtered constant) and includes j = i, so w is in units of
// the unary energy whatever the kernel widths. Unaries of +inf exclude a label.
//
// One iteration: messages M_i(l) = Σ_j k̂_ij Σ_l' μ_ij(l, l') Q_j(l'), then
// Q_i(l) ∝ exp(-U_i(l) + w M_i(l)) (softmax).
//
// How the lattice computes M with planarity (μ depends on i and on x_j - x_i, so it is
// no label matrix): per source label l' the lattice filters six value channels, Q, xQ,
// yQ, x²Q, xyQ, y²Q, which give for every i the k̂-weighted mass a_i(l') of label l' around
// i and the mean and covariance of the offsets x_j - x_i under it, hence the mean m and
// variance v of the plane shift s = p_i·(x_j - x_i). The shift's distribution is replaced
// by the Gaussian of the same mean and variance (moment matching), for which the sum
// over j of the Gaussian μ has a closed form:
//   M_i(l) ≈ Σ_l' a_i(l') sqrt(σ²/(σ²+v)) exp(-(l' - m - l)²/2(σ²+v)),  σ = σ_pln.
// It is exact when the shift is constant over the pixels carrying label l' near i,
// which is the planar case the term rewards (on a plane of slope p_i label l' lies on
// a line where p_i·x_j is fixed), and for p_i = 0 (v = m = 0: the plain Gaussian label
// compatibility). Terms beyond 5 standard deviations are dropped (< 1e-6 of a_i(l')).
// tests/mean_field_test.cpp measures this against the exact O(N² L²) messages.

#include "kernels_ref/local_planes.hpp"
#include "kernels_ref/permutohedral.hpp"

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace matchboost {

struct CrfParams {
  float sigma_app = 10.0f;   // colour kernel width, 8-bit colour units
  float sigma_loc = 10.0f;   // spatial kernel width, pixels
  float sigma_pln = 1.0f;    // label-compatibility width, labels (disparity pixels)
  // w, in units of the unary energy. 8: on the held-out Middlebury 2001 pair (bull) with
  // the shipped stereo model bad-2 fell from 2.7 % at 2 to 1.9 % at 8 and stayed there at
  // 16 and 32, confirmed on the training scenes (docs/models.md). Flow's differs:
  // flow_crf_defaults().
  float weight = 8.0f;
  int iterations = 5;        // at most
  float convergence = 1e-3f; // stop once no marginal changes by more than this
  // Refit local planes every iteration (else p_i = 0). Off: on the evaluation set the
  // planes raised the regularised bad-2 rate slightly (docs/models.md).
  bool planarity = false;
  int ransac_samples = 32;   // local_planes.hpp
  int ransac_hypotheses = 16;
  std::uint64_t seed = 1;
  // 0: the labels are one axis (stereo disparities). Else they form a row-major grid
  // this many labels wide (optical flow: rows of fx for each fy), and the compatibility
  // is the Gaussian of the distance in both grid axes, μ(l, l') = exp(-|g(l) - g(l')|²/2σ_pln²),
  // without planes (planarity must be off).
  int label_columns = 0;
};

// The image the kernels read: colour per pixel (any 3 components, e.g. B, G, R 0..255).
struct CrfImage {
  int width = 0, height = 0;
  std::span<const float> colour;  // width x height x 3
  std::size_t pixels() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
};

// Lattice features of the kernel k: (x/σ_loc, y/σ_loc, C/σ_app) per pixel.
std::vector<float> crf_features(const CrfImage& image, const CrfParams& params);

// Normalised Gaussian filtering of pixels x channels values (k̂-weighted means).
using NormalisedFilter = std::function<void(std::span<const float> in, int channels, std::span<float> out)>;
NormalisedFilter lattice_filter(const PermutohedralLattice& lattice);
NormalisedFilter brute_force_filter(std::span<const float> features, int dims);  // exact, O(N²)

// Messages M (pixels x labels) from marginals q (pixels x labels) and slopes
// (pixels x 2, labels per pixel; empty: p = 0), by the moment-matched filtering above.
// label_columns > 0: labels on that grid (CrfParams::label_columns), slopes empty; each
// target gathers the filtered mass of the sources within the truncation in both axes.
void filtered_messages(const NormalisedFilter& filter, const CrfImage& image, std::span<const float> q, int labels,
                       std::span<const float> slopes, float sigma_pln, std::span<float> messages, int label_columns = 0);
// The same with the buffers the planar messages fill (the moment values and their
// filtered means, 6 x pixels x labels each) kept by the caller, as the mean-field
// iterations do; without planes the filtered masses go straight into `messages`.
struct MessageScratch {
  std::vector<float> values, filtered;
};
void filtered_messages(const NormalisedFilter& filter, const CrfImage& image, std::span<const float> q, int labels,
                       std::span<const float> slopes, float sigma_pln, std::span<float> messages, int label_columns,
                       MessageScratch& scratch);
// The exact messages by brute force, O(N² L²): the test oracle.
void exact_messages(const CrfImage& image, const CrfParams& params, std::span<const float> q, int labels,
                    std::span<const float> slopes, std::span<float> messages);

// q = softmax(-unary + weight * messages) per pixel (messages empty: the unary alone);
// labels of +inf unary get 0 (all +inf: uniform). Returns the largest change of any
// entry of q (q's previous content; pass q sized pixels x labels).
float mean_field_update(std::span<const float> unary, std::span<const float> messages, float weight, int labels,
                        std::span<float> q);

// Per pixel the label of largest marginal (ties: the smaller label).
std::vector<int> argmax_labels(std::span<const float> q, int labels);

enum class MessagePassing { lattice, brute_force };

struct MeanFieldResult {
  std::vector<float> q;  // pixels x labels
  int iterations = 0;    // run (may stop early on convergence)
  std::vector<double> iteration_ms;
  std::vector<float> changes;  // largest marginal change per iteration
};

// The plane fit of iteration `iteration` (0-based): the CRF's kernel widths and RANSAC
// sizes, and a seed derived from params.seed and the iteration.
PlaneFitParams plane_fit_params(const CrfParams& params, int iteration);

// The local planes of iteration `iteration` (0-based) from the argmax labels of the
// current marginals: pixels x 2 slopes (x, y; labels per pixel).
using PlaneFit = std::function<std::vector<float>(int iteration, std::span<const int> argmax)>;
// The CRF's own: RANSAC (fit_local_planes) with plane_fit_params(params, iteration).
// Keeps a view of image.colour.
PlaneFit ransac_plane_fit(const CrfImage& image, const CrfParams& params);

// The planes one run fits, kept to give another run the same planes (lockstep): pass
// record(fit) to the first run and replay() to the second. Both capture this object.
class PlaneRecording {
 public:
  PlaneFit record(PlaneFit fit);  // fits by `fit` and keeps each iteration's planes
  PlaneFit replay() const;        // iteration k's kept planes (std::out_of_range past them)
  std::size_t iterations() const { return planes_.size(); }

 private:
  std::vector<std::vector<float>> planes_;
};

// Mean field from Q = softmax(-U): each iteration fits the local planes on the argmax of
// the current marginals (when params.planarity; by `planes`, empty: ransac_plane_fit),
// passes messages, and updates. Another fit serves to run in lockstep with another
// implementation: given the planes its run fitted, both runs see the same planes, so
// their marginals differ by rounding alone and not by the near-ties that RANSAC on the
// argmax turns into other planes (tools/bench_crf.cpp, tests/device_crf_test.cpp).
MeanFieldResult mean_field(const CrfImage& image, std::span<const float> unary, int labels, const CrfParams& params,
                           MessagePassing passing = MessagePassing::lattice, const PlaneFit& planes = {});

}  // namespace matchboost
