#include "host/crf/marginal_agreement.hpp"

#include "kernels_ref/mean_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace matchboost {

MarginalAgreement compare_marginals(std::span<const float> reference, std::span<const float> other, int labels,
                                    float tie_gap, float pixel_bound) {
  if (labels < 1 || reference.size() != other.size() || reference.size() % static_cast<std::size_t>(labels) != 0)
    throw std::invalid_argument("compare_marginals: the two marginal volumes differ in size");
  MarginalAgreement a;
  const auto ul = static_cast<std::size_t>(labels);
  a.pixels = reference.size() / ul;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels; ++i) {
    double pixel_max = 0.0;
    for (std::size_t l = 0; l < ul; ++l) {
      const double d = std::abs(static_cast<double>(reference[i * ul + l]) - other[i * ul + l]);
      pixel_max = std::max(pixel_max, d);
      sum += d;
    }
    a.max_abs = std::max(a.max_abs, pixel_max);
    if (pixel_max > pixel_bound) ++a.pixels_beyond;
  }
  a.mean_abs = reference.empty() ? 0.0 : sum / static_cast<double>(reference.size());
  const std::vector<int> best_ref = argmax_labels(reference, labels), best_other = argmax_labels(other, labels);
  for (std::size_t i = 0; i < a.pixels; ++i) {
    if (best_ref[i] == best_other[i]) continue;
    ++a.argmax_differ;
    const float gap = reference[i * ul + static_cast<std::size_t>(best_ref[i])] - reference[i * ul + static_cast<std::size_t>(best_other[i])];
    if (gap > tie_gap) ++a.argmax_differ_not_tie;
  }
  return a;
}

std::string MarginalAgreement::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "marginals max |difference| %.3g, mean %.3g, %zu of %zu pixels beyond the bound; argmax differs at %zu "
                "(%zu not near-ties)",
                max_abs, mean_abs, pixels_beyond, pixels, argmax_differ, argmax_differ_not_tie);
  return buf;
}

std::string MarginalAgreement::json() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\"marginals_max_abs_difference\":%.6g,\"marginals_mean_abs_difference\":%.6g,\"argmax_differ\":%zu,"
                "\"argmax_differ_not_tie\":%zu,\"pixels_beyond_bound\":%zu",
                max_abs, mean_abs, argmax_differ, argmax_differ_not_tie, pixels_beyond);
  return buf;
}

}  // namespace matchboost
