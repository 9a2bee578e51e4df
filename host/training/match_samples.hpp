#pragma once
// Training samples of the matching classifier (paper, "Training the classifier"): pixel
// pairs (x1 in the first image, x2 in the second) labelled match (+1) or non-match (-1).
//
//  * stereo: positives (x, x - round(d_gt)) at pixels with known disparity; negatives
//    (x, x - d) at random known pixels with |d - d_gt| > margin, d in [0, d_max]. The
//    default margin of 2 px is the bad-2 criterion: every negative is an answer the
//    standard metric counts as wrong, while disparities within it (sub-pixel ground
//    truth rounds to the positive by up to 0.5 px, and a shift of 1-2 px changes 4 x
//    4-cell bag-of-words rectangles very little) are neither class.
//    Optionally a fraction `near_fraction` of the negatives are near misses, d within
//    margin + near_band of the truth, the rest uniform over [0, d_max]. Winner-take-all
//    ranks the truth against the neighbouring disparities, which uniform negatives rarely
//    are, so near misses looked promising; measured on Middlebury they did not change the
//    bad-2 rate (docs/models.md), so the default is the paper's uniform sampling.
//    Optionally a fraction `surface_fraction` of them are other-surface negatives: d is
//    the (rounded) truth of a random pixel within `surface_reach` of x, drawn again until
//    it differs from x's truth by more than the margin. They fall where a depth edge
//    lies within the rectangles' reach, at the disparity of the surface across it: the
//    confusion behind the foreground fattening of window matchers, which uniform
//    negatives rarely pose (not in the paper).
//  * flow: positives (x, x + round(f_gt)); negatives (x, x + f) with |f - f_gt| >
//    margin (Euclidean), f in [-range, range]^2: near misses within margin + near_band
//    of round(f_gt) per component, the rest uniform.
//  * change: every pixel is (x, x); unchanged pixels are positives (they match),
//    changed ones negatives; unknown pixels are skipped.
//
// Deterministic for a seed: one SplitMix64 stream per pair (derive_seed).
#include "host/datasets/dataset.hpp"

#include <cstdint>
#include <vector>

namespace matchboost::training {

struct MatchSample {
  std::uint32_t pair = 0;  // index into the training pairs
  std::int32_t x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  std::int8_t label = 1;  // +1 match, -1 non-match
};

struct SamplingParams {
  std::uint64_t seed = 1;
  int positives_per_pair = 1000;   // stereo, flow: at most this many positives per pair (all if fewer)
  int negatives_per_positive = 50; // stereo, flow (paper: 50x as many negatives)
  double margin = 2.0;             // stereo, flow: a negative is farther than this from the truth, pixels
  double near_fraction = 0.0;      // stereo, flow: share of negatives drawn as near misses (measured: no gain)
  int near_band = 10;              // stereo, flow: near misses lie within margin + near_band, pixels
  double surface_fraction = 0.0;   // stereo: share of negatives at another surface's disparity
  int surface_reach = 24;          // stereo: that surface lies within this many pixels (per axis)
  int flow_range = 16;             // flow: negatives' flow components lie in [-range, range]
  int change_per_pair = 20000;     // change: at most this many pixels per pair, either class
};

// Samples of one pair (its index `pair`), sorted by (y1, x1, y2, x2) so that feature
// evaluation walks the integral images in memory order. Stereo negatives use
// d_max = ceil(max d_gt) of the pair.
std::vector<MatchSample> sample_pair(const datasets::GroundTruthPair& truth, datasets::Task task, std::uint32_t pair,
                                     const SamplingParams& params);

// The order sample_pair sorts by: (y1, x1, y2, x2, label).
bool in_sample_order(const MatchSample& a, const MatchSample& b);

// Stereo (CV_32FC1 disparity): whether pixel (x, y) has a usable truth (finite,
// non-negative, its match x - round(d) inside the second image), and the pair's d_max,
// ceil of the largest usable truth (0 when there is none).
bool is_known_disparity(const cv::Mat& disparity, int x, int y);
int stereo_disparity_range(const cv::Mat& disparity);

}  // namespace matchboost::training
