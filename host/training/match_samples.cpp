#include "host/training/match_samples.hpp"

#include "util/splitmix64.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace matchboost::training {

namespace {

using codebook::SplitMix64;

struct Pixel {
  int x, y;
};

// Draws min(count, pixels.size()) distinct pixels (partial Fisher-Yates).
std::vector<Pixel> draw_distinct(std::vector<Pixel> pixels, std::size_t count, SplitMix64& rng) {
  count = std::min(count, pixels.size());
  for (std::size_t i = 0; i < count; ++i) std::swap(pixels[i], pixels[i + rng.below(pixels.size() - i)]);
  pixels.resize(count);
  return pixels;
}

// What kind of negative is being drawn (uniform, near miss or other surface): decided by
// the first try, kept until one is accepted. With both fractions 0 it draws nothing from
// the stream, and with only near misses it draws what it drew before surfaces existed.
class NegativeKind {
 public:
  enum Kind { uniform, near_miss, other_surface };
  explicit NegativeKind(const SamplingParams& p)
      : reach(static_cast<int>(std::ceil(p.margin)) + p.near_band), near_(p.near_fraction), surface_(p.surface_fraction) {}
  Kind draw(SplitMix64& rng) {
    if (!decided_) {
      kind_ = uniform;
      if (near_ + surface_ > 0.0) {
        const double u = rng.unit();
        kind_ = u < near_ ? near_miss : u < near_ + surface_ ? other_surface : uniform;
      }
    }
    decided_ = true;
    return kind_;
  }
  void accepted() { decided_ = false; }
  const int reach;  // the largest offset of a near miss from the rounded truth, per component

 private:
  double near_, surface_;
  bool decided_ = false;
  Kind kind_ = uniform;
};

int uniform_int(SplitMix64& rng, int lo, int hi) {
  return lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1)));
}

void sample_stereo(const datasets::GroundTruthPair& t, std::uint32_t pair, const SamplingParams& p, SplitMix64& rng,
                   std::vector<MatchSample>& out) {
  const cv::Mat& d = t.disparity;
  if (d.type() != CV_32FC1 || d.size() != t.first.size())
    throw std::invalid_argument(t.name + ": stereo training needs a CV_32FC1 disparity the size of the images");
  std::vector<Pixel> known;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (is_known_disparity(d, x, y)) known.push_back({x, y});
  if (known.empty()) throw std::runtime_error(t.name + ": no pixel with a known disparity");
  const int range = stereo_disparity_range(d);
  for (const Pixel& q : draw_distinct(known, static_cast<std::size_t>(p.positives_per_pair), rng)) {
    const int dg = static_cast<int>(std::lround(d.at<float>(q.y, q.x)));
    out.push_back({pair, q.x, q.y, q.x - dg, q.y, 1});
  }
  const std::size_t negatives = (out.size()) * static_cast<std::size_t>(p.negatives_per_positive);
  // Rejection sampling; a pixel with no admissible negative (tiny x) is simply redrawn.
  // Each negative's kind (near miss or uniform) is decided once and kept through its
  // rejections, so the share of near misses is near_fraction however often either
  // kind is rejected.
  NegativeKind kind(p);
  for (std::size_t n = 0, tries = 0; n < negatives && tries < 100 * negatives + 1000; ++tries) {
    const NegativeKind::Kind k = kind.draw(rng);
    const Pixel q = known[rng.below(known.size())];
    const float dg = d.at<float>(q.y, q.x);
    int dd = 0;
    if (k == NegativeKind::near_miss) {
      dd = static_cast<int>(std::lround(dg)) + uniform_int(rng, -kind.reach, kind.reach);
    } else if (k == NegativeKind::other_surface) {
      const int sx = q.x + uniform_int(rng, -p.surface_reach, p.surface_reach);
      const int sy = q.y + uniform_int(rng, -p.surface_reach, p.surface_reach);
      if (sx < 0 || sy < 0 || sx >= d.cols || sy >= d.rows || !is_known_disparity(d, sx, sy)) continue;
      dd = static_cast<int>(std::lround(d.at<float>(sy, sx)));
    } else {
      dd = uniform_int(rng, 0, std::min(range, q.x));
    }
    if (dd < 0 || dd > std::min(range, q.x)) continue;
    if (std::fabs(static_cast<double>(dd) - static_cast<double>(dg)) <= p.margin) continue;
    out.push_back({pair, q.x, q.y, q.x - dd, q.y, -1});
    kind.accepted();
    ++n;
  }
}

void sample_flow(const datasets::GroundTruthPair& t, std::uint32_t pair, const SamplingParams& p, SplitMix64& rng,
                 std::vector<MatchSample>& out) {
  const cv::Mat& f = t.flow;
  if (f.type() != CV_32FC2 || f.size() != t.first.size())
    throw std::invalid_argument(t.name + ": flow training needs a CV_32FC2 flow the size of the images");
  const int w = f.cols, h = f.rows;
  std::vector<Pixel> known;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec2f v = f.at<cv::Vec2f>(y, x);
      if (!std::isfinite(v[0]) || !std::isfinite(v[1])) continue;
      const long x2 = x + std::lround(v[0]), y2 = y + std::lround(v[1]);
      if (x2 >= 0 && y2 >= 0 && x2 < w && y2 < h) known.push_back({x, y});
    }
  if (known.empty()) throw std::runtime_error(t.name + ": no pixel with a known flow inside the second image");
  for (const Pixel& q : draw_distinct(known, static_cast<std::size_t>(p.positives_per_pair), rng)) {
    const cv::Vec2f v = f.at<cv::Vec2f>(q.y, q.x);
    out.push_back({pair, q.x, q.y, q.x + static_cast<int>(std::lround(v[0])), q.y + static_cast<int>(std::lround(v[1])), 1});
  }
  const std::size_t negatives = out.size() * static_cast<std::size_t>(p.negatives_per_positive);
  NegativeKind kind(p);  // as for stereo
  for (std::size_t n = 0, tries = 0; n < negatives && tries < 100 * negatives + 1000; ++tries) {
    const bool near = kind.draw(rng) == NegativeKind::near_miss;
    const Pixel q = known[rng.below(known.size())];
    const cv::Vec2f v = f.at<cv::Vec2f>(q.y, q.x);
    int fx = 0, fy = 0;
    if (near) {
      fx = static_cast<int>(std::lround(v[0])) + uniform_int(rng, -kind.reach, kind.reach);
      fy = static_cast<int>(std::lround(v[1])) + uniform_int(rng, -kind.reach, kind.reach);
      if (std::abs(fx) > p.flow_range || std::abs(fy) > p.flow_range) continue;
    } else {
      fx = uniform_int(rng, -p.flow_range, p.flow_range);
      fy = uniform_int(rng, -p.flow_range, p.flow_range);
    }
    const int x2 = q.x + fx, y2 = q.y + fy;
    if (x2 < 0 || y2 < 0 || x2 >= w || y2 >= h) continue;
    if (std::hypot(static_cast<double>(fx) - v[0], static_cast<double>(fy) - v[1]) <= p.margin) continue;
    out.push_back({pair, q.x, q.y, x2, y2, -1});
    kind.accepted();
    ++n;
  }
}

void sample_change(const datasets::GroundTruthPair& t, std::uint32_t pair, const SamplingParams& p, SplitMix64& rng,
                   std::vector<MatchSample>& out) {
  const cv::Mat& c = t.change;
  if (c.type() != CV_8UC1 || c.size() != t.first.size())
    throw std::invalid_argument(t.name + ": change training needs a CV_8UC1 change mask the size of the images");
  std::vector<Pixel> known;
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x)
      if (c.at<std::uint8_t>(y, x) != datasets::kChangeUnknown) known.push_back({x, y});
  for (const Pixel& q : draw_distinct(known, static_cast<std::size_t>(p.change_per_pair), rng)) {
    const bool changed = c.at<std::uint8_t>(q.y, q.x) == datasets::kChangeYes;
    out.push_back({pair, q.x, q.y, q.x, q.y, static_cast<std::int8_t>(changed ? -1 : 1)});
  }
}

}  // namespace

std::vector<MatchSample> sample_pair(const datasets::GroundTruthPair& truth, datasets::Task task, std::uint32_t pair,
                                     const SamplingParams& params) {
  if (params.positives_per_pair < 1 || params.negatives_per_positive < 1 || params.change_per_pair < 1 ||
      params.flow_range < 0 || !(params.margin >= 0.0) || !(params.near_fraction >= 0.0 && params.near_fraction <= 1.0) ||
      params.near_band < 1 || !(params.surface_fraction >= 0.0 && params.near_fraction + params.surface_fraction <= 1.0) ||
      params.surface_reach < 1 || (task != datasets::Task::stereo && params.surface_fraction > 0.0))
    throw std::invalid_argument("sampling parameters out of range");
  SplitMix64 rng(codebook::derive_seed(params.seed, pair));
  std::vector<MatchSample> out;
  switch (task) {
    case datasets::Task::stereo: sample_stereo(truth, pair, params, rng, out); break;
    case datasets::Task::flow: sample_flow(truth, pair, params, rng, out); break;
    case datasets::Task::change: sample_change(truth, pair, params, rng, out); break;
  }
  std::sort(out.begin(), out.end(), in_sample_order);
  return out;
}

bool in_sample_order(const MatchSample& a, const MatchSample& b) {
  return std::tie(a.y1, a.x1, a.y2, a.x2, a.label) < std::tie(b.y1, b.x1, b.y2, b.x2, b.label);
}

bool is_known_disparity(const cv::Mat& disparity, int x, int y) {
  const float v = disparity.at<float>(y, x);
  return std::isfinite(v) && v >= 0.0f && x - static_cast<int>(std::lround(v)) >= 0;
}

int stereo_disparity_range(const cv::Mat& disparity) {
  float d_max = 0.0f;
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x)
      if (is_known_disparity(disparity, x, y)) d_max = std::max(d_max, disparity.at<float>(y, x));
  return static_cast<int>(std::ceil(d_max));
}

}  // namespace matchboost::training
