#include "host/training/hard_negatives.hpp"

#include "host/classifier.hpp"
#include "host/cost_volume.hpp"
#include "host/matcher.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace matchboost::training {

namespace {

// The positives of pair `pair`, in sample order (so by row).
std::vector<MatchSample> positives_of(const TrainingSet& set, std::uint32_t pair) {
  std::vector<MatchSample> out;
  for (const MatchSample& s : set.samples())
    if (s.pair == pair && s.label > 0) out.push_back(s);
  std::sort(out.begin(), out.end(), in_sample_order);
  return out;
}

}  // namespace

std::vector<MatchSample> mine_stereo_negatives(const TrainingSet& set, std::span<const datasets::GroundTruthPair> pairs,
                                               const model::Model& model, double margin, int per_positive) {
  if (model.stumps.empty()) throw std::invalid_argument("hard negatives: the model has no stump yet");
  if (per_positive < 1) throw std::invalid_argument("hard negatives: at least one per positive");
  if (pairs.size() != set.pair_count()) throw std::invalid_argument("hard negatives: the pairs are not the training set's");
  std::vector<MatchSample> mined;
  for (std::uint32_t p = 0; p < pairs.size(); ++p) {
    const cv::Mat& truth = pairs[p].disparity;
    if (truth.type() != CV_32FC1 || truth.size() != pairs[p].first.size())
      throw std::invalid_argument(pairs[p].name + ": mining hard negatives needs a CV_32FC1 disparity the size of the images");
    const std::vector<MatchSample> positives = positives_of(set, p);
    const RepresentationStack &first = set.first_stack(p), &second = set.second_stack(p);
    const int width = first.width(), range = stereo_disparity_range(truth);
    const std::vector<CandidateOffset> candidates = stereo_candidates(0, range);
    const std::size_t pair_begin = mined.size();
    std::size_t next = 0;  // the first positive not yet mined
    std::vector<std::pair<std::int32_t, int>> ranked;  // (-score, d): ascending = best first, ties to the smaller d
    compute_cost_volume(
        first, second, stumps_for(model, first), candidates,
        [&](int row_begin, int row_end, std::span<const std::int32_t> acc) {
          // Bands arrive in row order, so every positive not yet mined above row_end lies
          // in this band.
          for (; next < positives.size() && positives[next].y1 < row_end; ++next) {
            const MatchSample& s = positives[next];
            const double truth_d = truth.at<float>(s.y1, s.x1);
            const std::size_t at = (static_cast<std::size_t>(s.y1 - row_begin) * static_cast<std::size_t>(width) +
                                    static_cast<std::size_t>(s.x1)) * candidates.size();
            ranked.clear();
            for (int d = 0; d <= std::min(range, s.x1); ++d)
              if (std::fabs(d - truth_d) > margin) ranked.emplace_back(-acc[at + static_cast<std::size_t>(d)], d);
            const std::size_t take = std::min(ranked.size(), static_cast<std::size_t>(per_positive));
            std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(take), ranked.end());
            for (std::size_t k = 0; k < take; ++k)
              mined.push_back({p, s.x1, s.y1, s.x1 - ranked[k].second, s.y1, -1});
          }
        },
        nullptr, 0, 0, nullptr, CpuEvaluation::fast);
    std::sort(mined.begin() + static_cast<std::ptrdiff_t>(pair_begin), mined.end(), in_sample_order);
  }
  return mined;
}

}  // namespace matchboost::training
