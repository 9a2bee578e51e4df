#include "tools/stereo_scoring.hpp"

#include "host/datasets/scaling.hpp"
#include "host/evaluation/baselines.hpp"
#include "host/evaluation/hole_filling.hpp"
#include "host/sgm/sgm_stereo.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace matchboost::tools {

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

std::vector<ScoreColumn> stereo_score_columns(bool masked_regions) {
  std::vector<ScoreColumn> columns;
  for (const std::string region : {"noc", "all", "disc", "away"})
    for (const float t : evaluation::kBadThresholds)
      columns.push_back({"bad" + std::to_string(static_cast<int>(t)) + "_" + region, true, masked_regions || region == "all"});
  columns.push_back({"mae_noc", false, masked_regions});
  columns.push_back({"mae_all", false});
  columns.push_back({"density", true});
  return columns;
}

std::vector<double> stereo_score_row(const cv::Mat& raw_disparity, const evaluation::StereoTruth& truth) {
  std::size_t known = 0, estimated = 0;
  for (int y = 0; y < truth.disparity.rows; ++y)
    for (int x = 0; x < truth.disparity.cols; ++x)
      if (std::isfinite(truth.disparity.at<float>(y, x))) {
        ++known;
        if (std::isfinite(raw_disparity.at<float>(y, x))) ++estimated;
      }
  const evaluation::StereoScores s =
      evaluation::score_disparity(evaluation::fill_disparity_holes(raw_disparity), truth);
  std::vector<double> row(s.bad_nonoccluded.begin(), s.bad_nonoccluded.end());
  row.insert(row.end(), s.bad_all.begin(), s.bad_all.end());
  row.insert(row.end(), s.bad_discontinuities.begin(), s.bad_discontinuities.end());
  row.insert(row.end(), s.bad_away_from_edges.begin(), s.bad_away_from_edges.end());
  row.push_back(s.mae_nonoccluded);
  row.push_back(s.mae_all);
  row.push_back(known == 0 ? std::nan("") : static_cast<double>(estimated) / static_cast<double>(known));
  return row;
}

void add_disparity_row(ScoreTable& table, const std::string& pair, const std::string& method, const cv::Mat& disparity,
                       const evaluation::StereoTruth& truth, double milliseconds) {
  table.add(pair, method, stereo_score_row(disparity, truth), milliseconds);
}

void add_model_rows(ScoreTable& table, const std::string& pair, const StereoVolume& volume,
                    const evaluation::StereoTruth& truth, double milliseconds, bool to_truth_size) {
  const cv::Mat disparity = winner_take_all(volume);
  cv::Mat checked = disparity.clone();
  checked.setTo(std::numeric_limits<float>::quiet_NaN(), inverse_match_valid(volume) == 0);
  const auto scored = [&](const cv::Mat& d) { return to_truth_size ? datasets::scale_disparity(d, truth.disparity.size()) : d; };
  table.add(pair, "model", stereo_score_row(scored(disparity), truth), milliseconds);
  table.add(pair, "model_lrc", stereo_score_row(scored(checked), truth), milliseconds);
}

void add_stereo_baseline_rows(ScoreTable& table, const std::string& pair, const cv::Mat& left, const cv::Mat& right,
                              int max_disparity, const evaluation::StereoTruth& truth) {
  const auto add = [&](const char* method, const auto& run) {
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat disparity = run();
    const double ms = elapsed_ms(start);
    table.add(pair, method, stereo_score_row(disparity, truth), ms);
  };
  add("census_sgm", [&] { return census_sgm_disparity(left, right, max_disparity); });
  add("sgbm", [&] { return evaluation::sgbm_disparity(left, right, max_disparity); });
  add("bm", [&] { return evaluation::bm_disparity(left, right, max_disparity); });
}

void add_mean_rows(ScoreTable& table) {
  for (const std::string& method : table.methods()) table.add_summary("mean", method, table.means(method));
}

}  // namespace matchboost::tools
