#pragma once
// Local planes for the CRF's planarity term (paper, eq. 7): for every pixel i the slope
// p_i of the plane through (x_i, d_i) that maximises the kernel-weighted count of
// neighbours j whose label lies within 1 of it,
//     p_i = argmax_p Σ_j k_ij [|d_j - d_i - p·(x_j - x_i)| <= 1],
//     k_ij = exp(-|C_i - C_j|²/2σ_app² - |x_i - x_j|²/2σ_loc²).
// (The paper writes the residual as d_i - d_j - p·(x_j - x_i); that is the same problem
// with p negated. Here p is the slope itself, d_j ≈ d_i + p·(x_j - x_i).)
//
// Solved by RANSAC on a Monte Carlo estimate of the support: `samples` neighbours are
// drawn from the spatial Gaussian (σ_loc) around i and weighted by the colour kernel,
// which estimates the sum over all j up to a constant factor; hypotheses are the
// fronto-parallel plane p = 0 and planes through i and two drawn neighbours; the best is
// refined by weighted least squares on its inliers and kept if that does not lose
// support. Every pixel draws from its own SplitMix64 stream of (seed, pixel), so the
// result is a fixed function of the inputs and the seed.

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

struct PlaneFitParams {
  float sigma_app = 10.0f;  // colour units
  float sigma_loc = 10.0f;  // pixels
  int samples = 32;         // drawn neighbours per pixel
  int hypotheses = 16;      // random planes per pixel, besides p = 0
  float inlier = 1.0f;      // the paper's σ = 1 px
  float max_slope = 1.5f;   // |p_x|, |p_y| above this are rejected as degenerate samples
  std::uint64_t seed = 1;
};

// labels: per pixel its current label (e.g. the argmax of its marginal), row-major,
// width x height; colour: width x height x 3. Returns slopes (p_x, p_y) per pixel in
// labels per pixel, width x height x 2. Throws std::invalid_argument on size mismatches.
std::vector<float> fit_local_planes(int width, int height, std::span<const float> colour, std::span<const int> labels,
                                    const PlaneFitParams& params);

}  // namespace matchboost
