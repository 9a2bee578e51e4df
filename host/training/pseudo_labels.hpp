#pragma once
// Pseudo ground truth for stereo pairs that have none, so that a matcher can be learned
// for a new camera (self-supervised adaptation): a matcher that needs no training, census
// + SGM (host/sgm/sgm_stereo.hpp, with its left-right check), labels the pixels it is
// surest of, and training takes those labels as it takes ground truth (negatives drawn
// around them as the paper draws them). Any SGM cost can teach instead: a learned model's
// cost fused with census (the adapted model relabelling, and training again).
//
// Confidence is read from SGM's aggregated volume S, two of the measures Hu & Mordohai
// (PAMI 2012) found among the best:
//  * peak ratio (their PKR): (c2m + 1) / (c1 + 1), c1 the least cost of the pixel and c2m
//    the least of its other local minima (no other minimum: the largest cost, how far
//    the one valley rises). A second valley as deep as the winner's is the ambiguity of
//    repeated texture.
//  * left-right difference (their LRD): (c2 - c1) / (|c1 - min_d S_R(x - d1, d)| + 1),
//    c2 the second least cost and S_R the right view's costs, read from the same volume:
//    a clear margin that the other view confirms.
// The +1 keeps integer costs of 0 finite. Of the pixels that pass the left-right check,
// the most confident `keep_share` become labels (a rank, so the two measures are compared
// at one density, as sparsification curves compare them).
#include "host/vk/context.hpp"
#include "kernels_ref/census.hpp"
#include "kernels_ref/sgm.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace matchboost::training {

enum class Confidence { peak_ratio, left_right_difference };
const char* confidence_name(Confidence measure);                       // "pkr", "lrd"
std::optional<Confidence> confidence_named(std::string_view name);

struct PseudoLabelParams {
  int max_disparity = 0;  // the teacher's range 0 .. max_disparity at the pair's size; > 0
  CensusWindow census;
  SgmParams penalties;  // census + SGM's own (eval's census + SGM baseline)
  Confidence measure = Confidence::peak_ratio;
  double keep_share = 0.5;  // of the left-right consistent pixels, in (0, 1]
};

struct PseudoLabels {
  cv::Mat disparity;   // CV_32FC1: the teacher's disparity at kept pixels, NaN elsewhere
  cv::Mat teacher;     // CV_32FC1: census + SGM's disparity, NaN where the left-right check fails
  cv::Mat confidence;  // CV_32FC1: the measure where the left-right check passes, NaN elsewhere
};

// left, right: CV_8UC3 of one size. Census and SGM on `device` when one is given (the
// same bits). std::invalid_argument for parameters out of range.
PseudoLabels pseudo_labels(const cv::Mat& left, const cv::Mat& right, const PseudoLabelParams& params,
                           const vk::Context* device = nullptr);

// The same with `cost` (8-bit, as sgm_aggregate takes it, over 0 .. params.max_disparity
// of `left`) aggregated with `penalties` as the teacher; params.census and
// params.penalties are not used.
PseudoLabels pseudo_labels_from_cost(std::span<const std::uint8_t> cost, const cv::Mat& left, const SgmParams& penalties,
                                     const PseudoLabelParams& params, const vk::Context* device = nullptr);

}  // namespace matchboost::training
