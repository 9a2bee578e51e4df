#pragma once
// Scoring disparity maps against ground truth the one way `matchboost eval --mode stereo`
// and `matchboost stereo --truth` both do: density of the raw map, holes filled as the
// KITTI devkit fills them, then the bad-pixel rates and mean absolute errors; and the
// OpenCV baselines (StereoSGBM, StereoBM) run and scored on the same pair.
#include "host/evaluation/metrics.hpp"
#include "host/pipeline/disparity.hpp"
#include "tools/score_table.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace matchboost::tools {

// bad1..4 over non-occluded pixels, all known pixels and those near depth
// discontinuities, MAE of the first two, density. Without masked regions (one
// ground-truth image, no masks) the non-occluded and discontinuity columns are kept
// but not shown.
std::vector<ScoreColumn> stereo_score_columns(bool masked_regions = true);

// One row of stereo_score_columns for a raw disparity map (NaN = no estimate).
std::vector<double> stereo_score_row(const cv::Mat& raw_disparity, const evaluation::StereoTruth& truth);

// Adds the rows "model" (winner-take-all of the volume) and "model_lrc" (the same with
// the pixels failing inverse matching as holes). With `to_truth_size`, a volume matched
// smaller than the truth: both maps are brought up to its size first (scale_disparity).
void add_model_rows(ScoreTable& table, const std::string& pair, const StereoVolume& volume,
                    const evaluation::StereoTruth& truth, double milliseconds, bool to_truth_size = false);

// A row for any other disparity map (e.g. "model_crf", the regularised one).
void add_disparity_row(ScoreTable& table, const std::string& pair, const std::string& method, const cv::Mat& disparity,
                       const evaluation::StereoTruth& truth, double milliseconds);
// Runs census + SGM (host/sgm/sgm_stereo.hpp), StereoSGBM and StereoBM over
// 0..max_disparity and adds their rows "census_sgm", "sgbm", "bm".
void add_stereo_baseline_rows(ScoreTable& table, const std::string& pair, const cv::Mat& left, const cv::Mat& right,
                              int max_disparity, const evaluation::StereoTruth& truth);

// Prints the "mean" row of every method of the table.
void add_mean_rows(ScoreTable& table);

}  // namespace matchboost::tools
