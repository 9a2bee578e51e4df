#include "host/training/training_set.hpp"

#include "host/training/stump_fit.hpp"
#include "kernels_ref/soft_assign.hpp"
#include "util/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace matchboost::training {

TrainingSet::TrainingSet(std::span<const datasets::GroundTruthPair> pairs, datasets::Task task,
                         const StackConfig& config, const SamplingParams& sampling,
                         const std::function<void(std::size_t, std::size_t)>& on_pair) {
  stacks_.reserve(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const datasets::GroundTruthPair& p = pairs[i];
    std::vector<MatchSample> drawn = sample_pair(p, task, static_cast<std::uint32_t>(i), sampling);
    if (drawn.empty()) throw std::runtime_error(p.name + ": no training sample could be drawn");
    // The fast CPU stack is bit-identical to the reference one (and much faster).
    stacks_.push_back({RepresentationStack(p.first, config, StackPath::cpu_fast),
                       RepresentationStack(p.second, config, StackPath::cpu_fast)});
    append_samples(drawn);
    if (on_pair) on_pair(i + 1, pairs.size());
  }
  if (positives_ == 0 || positives_ == samples_.size())
    throw std::runtime_error("training needs samples of both classes; got " + std::to_string(positives_) +
                             " positives of " + std::to_string(samples_.size()));
}

void TrainingSet::append_samples(std::span<const MatchSample> more) {
  for (const MatchSample& s : more) {
    positives_ += s.label > 0 ? 1 : 0;
    const int cell = stacks_.at(s.pair).first.cell();
    cell_positions_.push_back({s.x1 / cell, s.y1 / cell, s.x2 / cell, s.y2 / cell});
  }
  samples_.insert(samples_.end(), more.begin(), more.end());
}

// Calls per_sample(k, sum1, sum2, area, unit) for every sample (the k-th of the subset),
// with the exact box sums over the common window (area 0 when it is empty) and the
// representation's fixed-point unit for that sample's pair.
template <typename PerSample>
void TrainingSet::for_each_sample(const RectangleSets& rectangles, Representation r, std::uint32_t rectangle,
                                  std::uint32_t channel, std::span<const std::uint32_t> subset,
                                  PerSample&& per_sample) const {
  const auto ri = static_cast<std::size_t>(r);
  const box::BoxRect rect = rectangles[ri].at(rectangle);
  std::uint32_t current = UINT32_MAX;
  std::span<const std::uint32_t> plane1, plane2;
  int gw = 0, gh = 0, cell = 1;
  float unit = 1.0f;
  const std::size_t count = subset.empty() ? samples_.size() : subset.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = subset.empty() ? k : subset[k];
    const MatchSample& s = samples_[i];
    if (s.pair != current) {
      current = s.pair;
      const PairStacks& st = stacks_[s.pair];
      const IntegralPlanes &p1 = st.first.host_integral(r), &p2 = st.second.host_integral(r);
      if (channel >= static_cast<std::uint32_t>(p1.shape.channels))
        throw std::out_of_range("training: channel " + std::to_string(channel) + " of a " +
                                std::to_string(p1.shape.channels) + "-channel representation");
      plane1 = p1.plane(static_cast<int>(channel));
      plane2 = p2.plane(static_cast<int>(channel));
      gw = p1.shape.grid_width();
      gh = p1.shape.grid_height();
      cell = p1.shape.cell;
      if (cell != 1 && cell != st.first.cell())
        throw std::logic_error("training: a representation on cells of " + std::to_string(cell) + " in a stack of cells of " +
                               std::to_string(st.first.cell()));
      unit = r == Representation::texton_mean ? static_cast<float>(st.first.texton_scale()) : static_cast<float>(kWeightOne);
    }
    const CellPositions& c = cell_positions_[i];
    const bool on_cells = cell != 1;
    const int p1x = on_cells ? c.x1 : s.x1, p1y = on_cells ? c.y1 : s.y1;
    const int p2x = on_cells ? c.x2 : s.x2, p2y = on_cells ? c.y2 : s.y2;
    const box::BoxRect w = box::common_window(p1x, p1y, p2x, p2y, rect, gw, gh);
    if (box::window_is_empty(w)) {
      per_sample(k, 0, 0, 0, unit);
      continue;
    }
    const box::Box b1 = box::box_at(p1x, p1y, w, gw, gh), b2 = box::box_at(p2x, p2y, w, gw, gh);
    per_sample(k, box::box_sum(plane1, gw, b1), box::box_sum(plane2, gw, b2), box::box_area(b1), unit);
  }
}

void TrainingSet::evaluate(const RectangleSets& rectangles, FeatureDimension dim, std::span<float> values) const {
  evaluate(rectangles, dim, {}, values);  // an empty subset: every sample
}

void TrainingSet::evaluate(const RectangleSets& rectangles, FeatureDimension dim, std::span<const std::uint32_t> subset,
                           std::span<float> values) const {
  if (values.size() != (subset.empty() ? samples_.size() : subset.size()))
    throw std::invalid_argument("training: one value per sample (of the subset, if one is given) expected");
  for (std::size_t k = 1; k < subset.size(); ++k)
    if (subset[k] <= subset[k - 1]) throw std::invalid_argument("training: a subset's indices must ascend");
  if (!subset.empty() && subset.back() >= samples_.size())
    throw std::out_of_range("training: a subset names sample " + std::to_string(subset.back()) + " of " +
                            std::to_string(samples_.size()));
  for_each_sample(rectangles, dim.representation, dim.rectangle, dim.channel, subset,
                  [&](std::size_t i, int sum1, int sum2, int area, float unit) {
                    const double difference = static_cast<double>(sum1) - static_cast<double>(sum2);
                    values[i] = area == 0 ? kAlwaysBelow
                                          : static_cast<float>((dim.absolute ? std::fabs(difference) : difference) /
                                                               (static_cast<double>(area) * static_cast<double>(unit)));
                  });
}

void TrainingSet::stump_outputs(const RectangleSets& rectangles, const model::Stump& stump,
                                std::span<std::int32_t> out) const {
  if (out.size() != samples_.size()) throw std::invalid_argument("training: one output per sample expected");
  for_each_sample(rectangles, stump.representation, stump.rectangle, stump.channel, {},
                  [&](std::size_t i, int sum1, int sum2, int area, float unit) {
                    out[i] = box::stump_value(sum1, sum2, area, stump.theta * unit, stump.absolute, stump.a, stump.b);
                  });
}

}  // namespace matchboost::training
