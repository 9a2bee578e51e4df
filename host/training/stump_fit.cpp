#include "host/training/stump_fit.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::training {

namespace {

// Sorted candidate thresholds: midpoints between consecutive distinct finite values of
// an evenly spaced subsample (a deterministic function of the values).
std::vector<float> candidate_thresholds(std::span<const float> values, int max_thresholds) {
  constexpr std::size_t kSubsample = 4096;
  const std::size_t step = std::max<std::size_t>(1, values.size() / kSubsample);
  std::vector<float> sample;
  sample.reserve(values.size() / step + 1);
  for (std::size_t i = 0; i < values.size(); i += step)
    if (values[i] != kAlwaysBelow) sample.push_back(values[i]);
  std::sort(sample.begin(), sample.end());
  sample.erase(std::unique(sample.begin(), sample.end()), sample.end());
  std::vector<float> thresholds;
  if (sample.size() < 2) {
    // One distinct value (or none): the only split is "that value or below" vs "above".
    if (sample.size() == 1) thresholds.push_back(sample[0]);
    return thresholds;
  }
  const std::size_t gaps = sample.size() - 1, wanted = std::min<std::size_t>(gaps, static_cast<std::size_t>(max_thresholds));
  for (std::size_t k = 0; k < wanted; ++k) {
    // Gap k of `wanted`, spread evenly over the sorted distinct values (quantiles).
    const std::size_t g = (k * gaps + gaps / 2) / wanted;
    const float lo = sample[g], hi = sample[g + 1];
    float mid = lo + (hi - lo) * 0.5f;
    if (!(mid > lo)) mid = hi;  // adjacent floats: lo < theta would be impossible otherwise
    if (thresholds.empty() || mid > thresholds.back()) thresholds.push_back(mid);
  }
  return thresholds;
}

// The bin of each value, k = the number of thresholds below it (std::lower_bound's
// index), by a branch-free binary search: the thresholds padded with +inf to a power
// of two above their count, halved in fixed steps. The values are in random order, so
// lower_bound's branches were mispredicted about half the time.
class ThresholdBins {
 public:
  explicit ThresholdBins(const std::vector<float>& thresholds) {
    std::size_t size = 1;
    while (size <= thresholds.size()) size *= 2;
    padded_.assign(size, std::numeric_limits<float>::infinity());
    std::copy(thresholds.begin(), thresholds.end(), padded_.begin());
  }
  std::size_t bin(float v) const {
    std::size_t k = 0;
    for (std::size_t step = padded_.size() / 2; step > 0; step /= 2) k += padded_[k + step - 1] < v ? step : 0;
    return k;
  }

 private:
  std::vector<float> padded_;
};

}  // namespace

StumpFit fit_stump(std::span<const float> values, std::span<const std::int8_t> labels, std::span<const double> weights,
                   int max_thresholds) {
  if (labels.size() != values.size() || weights.size() != values.size())
    throw std::invalid_argument("fit_stump: values, labels and weights differ in length");
  if (max_thresholds < 1 || max_thresholds > kMaxThresholds)
    throw std::invalid_argument("fit_stump: max_thresholds must lie in [1, " + std::to_string(kMaxThresholds) + "]");
  StumpFit best;
  const std::vector<float> thresholds = candidate_thresholds(values, max_thresholds);
  if (thresholds.empty()) return best;

  // Bin k holds the values in (thresholds[k-1], thresholds[k]]; bin T those above all.
  const std::size_t bins = thresholds.size() + 1;
  const ThresholdBins search(thresholds);
  // All bins first, then the sums: in one loop each sample's search waited for the
  // previous sample's additions into memory (a store the next search might alias), which
  // made the loop three times slower than the two.
  std::vector<std::uint16_t> bin_of(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    bin_of[i] = static_cast<std::uint16_t>(search.bin(values[i]));  // kAlwaysBelow (-inf) lands in bin 0
  std::vector<double> bin_weight(bins, 0.0), bin_label(bins, 0.0);
  for (std::size_t i = 0; i < values.size(); ++i) {
    bin_weight[bin_of[i]] += weights[i];
    bin_label[bin_of[i]] += weights[i] * labels[i];
  }
  double total_weight = 0.0, total_label = 0.0;
  for (std::size_t k = 0; k < bins; ++k) {
    total_weight += bin_weight[k];
    total_label += bin_label[k];
  }
  double low_weight = 0.0, low_label = 0.0;
  for (std::size_t k = 0; k + 1 < bins; ++k) {
    low_weight += bin_weight[k];
    low_label += bin_label[k];
    const double high_weight = total_weight - low_weight, high_label = total_label - low_label;
    if (low_weight <= 0.0 || high_weight <= 0.0) continue;
    const double gain = low_label * low_label / low_weight + high_label * high_label / high_weight;
    if (!best.valid || gain > best.gain) {
      best = {thresholds[k], low_label / low_weight, high_label / high_weight, gain, true};
    }
  }
  return best;
}

}  // namespace matchboost::training
