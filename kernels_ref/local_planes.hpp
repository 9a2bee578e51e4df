#pragma once
// Local planes for the CRF's planarity term (paper, eq. 7): for every pixel i the slope
// p_i of the local plane with the largest kernel-weighted count of neighbours j whose
// label lies within 1 of it,
//     (c_i, p_i) = argmax_{c,p} Σ_j k_ij [|d_j - d_i - c - p·(x_j - x_i)| <= 1],
//     k_ij = exp(-|C_i - C_j|²/2σ_app² - |x_i - x_j|²/2σ_loc²),
// j = i included (k_ii = 1). Here p is the slope itself, d_j ≈ d_i + c + p·(x_j - x_i);
// the paper writes the residual as d_i - d_j - p·(x_j - x_i), the same problem with p
// negated.
//
// One deviation from eq. 7: the plane's offset c is free, where the paper's plane passes
// through (x_i, d_i) itself. The labels are the argmax of the current marginals, and
// where d_i is an outlier (a fifth of the pixels of a Middlebury unary) an anchored plane
// is bent through the wrong label, steeply enough to catch a few neighbours, and its
// spread-out compatibility then keeps the CRF from correcting the outlier. Measured with
// the shipped model on middlebury_v2 venus (bad-2 non-occluded, weight 8, every pixel's
// unary kept): unary 6.55 %, CRF without planes 0.92 %, with anchored planes 3.85 %, with
// free-offset planes 1.14 %. Only the slope is used (the compatibility is centred on
// each label).
//
// Solved by RANSAC on a Monte Carlo estimate of the support: `samples` neighbours are
// drawn from the spatial Gaussian (σ_loc) around i and weighted by the colour kernel,
// which estimates the sum over all j up to a constant factor; hypotheses are the
// fronto-parallel plane through i, and per draw the fronto-parallel plane at a drawn
// sample's label and the plane through three drawn samples; the best is refined by
// weighted least squares on its inliers and kept if that does not lose support. Every
// pixel draws from its own SplitMix64 stream of (seed, pixel), so the result is a fixed
// function of the inputs and the seed.

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

struct PlaneFitParams {
  float sigma_app = 10.0f;  // colour units
  float sigma_loc = 10.0f;  // pixels
  int samples = 32;         // drawn neighbours per pixel
  int hypotheses = 16;      // draws per pixel (each a fronto-parallel and a slanted plane), besides p = 0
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
