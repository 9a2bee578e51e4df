#pragma once
// One round of GentleBoost (Friedman, Hastie & Tibshirani 2000, "Additive logistic
// regression", algorithm 4) for one feature dimension: the decision stump
//
//   h(v) = below   if v <= theta
//          above   if v >  theta
//
// that minimises the weighted squared error sum_i w_i (z_i - h(v_i))^2 over labels
// z_i = +1 / -1. For a fixed theta the least-squares values are the weighted label means
// of the two sides (below = b, above = a + b in the paper's h = a [v > theta] + b), and
// the error is sum w z^2 - (S_lo^2 / W_lo + S_hi^2 / W_hi) with S = sum w z and W = sum w
// of a side: the best theta maximises gain = S_lo^2 / W_lo + S_hi^2 / W_hi.
//
// Brute force over candidate thresholds: the midpoints between consecutive distinct
// values of an evenly spaced subsample of the values, sorted (quantiles of the data, at
// most `max_thresholds`). Each sample is then binned once and the gain of every
// threshold read off prefix sums: O(N log T) per dimension instead of sorting N values.
#include <cstdint>
#include <limits>
#include <span>

namespace matchboost::training {

// A value that is below every threshold: the evaluator's "empty common window", which
// always gives b.
inline constexpr float kAlwaysBelow = -std::numeric_limits<float>::infinity();

struct StumpFit {
  float theta = 0.0f;
  double below = 0.0;  // b
  double above = 0.0;  // a + b
  double gain = 0.0;   // S_lo^2 / W_lo + S_hi^2 / W_hi; larger is better
  bool valid = false;  // false when no threshold splits the samples into two non-empty sides
};

// Bins are numbered in 16 bits.
inline constexpr int kMaxThresholds = 65534;

// labels: +1 / -1; weights: non-negative. All spans the same length. max_thresholds in
// [1, kMaxThresholds].
StumpFit fit_stump(std::span<const float> values, std::span<const std::int8_t> labels, std::span<const double> weights,
                   int max_thresholds = 64);

}  // namespace matchboost::training
