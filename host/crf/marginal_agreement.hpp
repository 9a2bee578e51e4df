#pragma once
// How closely two runs of the CRF's mean field agree (the device against the CPU
// reference): the largest and mean difference of the marginals, and the pixels whose
// winning label differs, split into near-ties (the other run's winner is within
// `tie_gap` of the best marginal in the reference) and real disagreements, and the
// pixels where some marginal differs by more than `pixel_bound`.
//
// With planarity, a near-tie decided differently in some iteration gives a pixel a
// different argmax label, hence RANSAC different inliers and possibly planes for the
// pixels around it (the fit is discontinuous in its labels): those pixels then differ
// by far more than rounding, and may change their winner. Such differences are counted,
// not excused: the bench bounds how many there are.

#include <cstddef>
#include <span>
#include <string>

namespace matchboost {

// The bounds the device's flat mean field is held to (tests/device_crf_test.cpp measures
// them): messages and softmax are float on the device and double in the reference, which
// leaves a marginal within 1e-5 (measured 3e-7 after 3 iterations; a wrong term moves
// marginals by more than 1e-2), and a winner may differ only where the best two
// marginals are within 1e-4.
inline constexpr float kMarginalTieGap = 1e-4f, kMarginalPixelBound = 1e-5f;

struct MarginalAgreement {
  double max_abs = 0.0, mean_abs = 0.0;  // over all pixels x labels
  std::size_t pixels = 0;
  std::size_t argmax_differ = 0;         // pixels whose argmax differs
  std::size_t argmax_differ_not_tie = 0; // of those, not near-ties
  std::size_t pixels_beyond = 0;         // pixels with a marginal off by more than pixel_bound

  // Without planarity: every marginal within pixel_bound and no argmax difference beyond
  // near-ties. With planarity: the same except on at most `max_fraction` of the pixels.
  bool acceptable(double max_fraction) const {
    return static_cast<double>(pixels_beyond) <= max_fraction * static_cast<double>(pixels) &&
           argmax_differ_not_tie <= pixels_beyond;
  }
  std::string describe() const;
  std::string json() const;  // "key":value members
};

// reference and other: pixels x labels marginals of the same problem.
MarginalAgreement compare_marginals(std::span<const float> reference, std::span<const float> other, int labels,
                                    float tie_gap, float pixel_bound);

}  // namespace matchboost
