// `matchboost pseudo-labels`: what self-supervised training (`train --unlabelled`) would
// take as ground truth for the pairs of a folder, and, where a pair has ground truth, how
// much of it is wrong. The ground truth is read only to score the labels.
#include "host/datasets/dataset.hpp"
#include "host/io/kitti_png.hpp"
#include "tools/commands.hpp"
#include "tools/pseudo_label_options.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace matchboost::tools {

namespace {

// Percentages of a pair's labels; `wrong_*` over labels where the truth is known
// (non-occluded where the dataset says), NaN without truth.
struct LabelScores {
  double consistent = 0, labelled = 0;  // of all pixels: passing the left-right check, kept
  double scored = 0;                    // of the labels: with truth
  double wrong_1 = NAN, wrong_3 = NAN;  // of the scored labels: |d - d_gt| > 1, > 3 px
  double teacher_bad_3 = NAN;           // the teacher alone where its left-right check passes
};

LabelScores score_labels(const training::PseudoLabels& labels, const datasets::GroundTruthPair& pair) {
  LabelScores s;
  const double pixels = static_cast<double>(labels.disparity.total());
  s.consistent = 100.0 * cv::countNonZero(labels.teacher == labels.teacher) / pixels;  // NaN != NaN
  const int kept = cv::countNonZero(labels.disparity == labels.disparity);
  s.labelled = 100.0 * kept / pixels;
  if (pair.disparity.empty()) return s;
  long scored = 0, wrong_1 = 0, wrong_3 = 0, truth_pixels = 0, teacher_bad = 0;
  for (int y = 0; y < pair.disparity.rows; ++y)
    for (int x = 0; x < pair.disparity.cols; ++x) {
      const float truth = pair.disparity.at<float>(y, x);
      if (!std::isfinite(truth) || (!pair.nonoccluded.empty() && pair.nonoccluded.at<unsigned char>(y, x) == 0)) continue;
      const float teacher = labels.teacher.at<float>(y, x), label = labels.disparity.at<float>(y, x);
      if (std::isfinite(teacher)) {
        ++truth_pixels;
        teacher_bad += std::abs(teacher - truth) > 3.0f;
      }
      if (!std::isfinite(label)) continue;
      ++scored;
      wrong_1 += std::abs(label - truth) > 1.0f;
      wrong_3 += std::abs(label - truth) > 3.0f;
    }
  s.scored = kept > 0 ? 100.0 * static_cast<double>(scored) / kept : 0.0;
  if (scored > 0) {
    s.wrong_1 = 100.0 * static_cast<double>(wrong_1) / static_cast<double>(scored);
    s.wrong_3 = 100.0 * static_cast<double>(wrong_3) / static_cast<double>(scored);
  }
  if (truth_pixels > 0) s.teacher_bad_3 = 100.0 * static_cast<double>(teacher_bad) / static_cast<double>(truth_pixels);
  return s;
}

}  // namespace

int run_pseudo_labels(std::span<char* const> args) {
  cli::ArgParser parser("pseudo-labels",
                        "The pseudo ground truth `train --unlabelled` learns from, for every stereo pair of a folder\n"
                        "(any layout, with or without ground truth): census + SGM's disparity (or a --pseudo-teacher\n"
                        "model's, fused with census) where its left-right check passes and its confidence is among the\n"
                        "highest --pseudo-keep of those pixels. Prints per pair the share of pixels that pass the check\n"
                        "and that become labels and, where the pair has ground truth (non-occluded where the dataset\n"
                        "marks it), the share of labels off by more than 1 and 3 px, and the teacher's own where its\n"
                        "check passes; with --out, writes each pair's labels as a KITTI disparity PNG (0 = no label)\n"
                        "named after the pair.");
  parser.option("data", "DIR", "", "folder of stereo pairs (required)");
  parser.option("scale", "F", "1", "resize the images (and the truth) by this factor first");
  add_pseudo_label_options(parser);
  parser.option("out", "DIR", "", "write NAME.png label maps here");
  if (!parser.parse(args, std::cout)) return 0;
  if (parser.get("data").empty()) throw cli::UsageError("pseudo-labels: --data DIR is required");
  const double scale = parser.get_double("scale");
  if (!(scale > 0.0)) throw cli::UsageError("pseudo-labels: --scale must be positive");
  const PseudoLabeller labeller(parser, scale);
  const std::string out = parser.get("out");
  if (!out.empty()) std::filesystem::create_directories(out);

  const std::vector<datasets::PairEntry> entries =
      datasets::list_pairs(parser.get("data"), datasets::Task::stereo, datasets::Truth::optional);
  std::printf("pseudo-labels: %zu pairs in %s, %s\n", entries.size(), parser.get("data").c_str(),
              labeller.description().c_str());
  std::printf("%-40s %10s %9s %9s %9s %9s %13s\n", "pair", "lr-check%", "labels%", "scored%", "wrong>1%", "wrong>3%",
              "teacher-bad3%");
  double sum_labelled = 0, sum_wrong_3 = 0, sum_teacher = 0;
  int with_truth = 0;
  for (const datasets::PairEntry& entry : entries) {
    const datasets::GroundTruthPair pair = datasets::load_pair(entry, datasets::Task::stereo, scale);
    const training::PseudoLabels labels = labeller.label(pair.first, pair.second);
    const LabelScores s = score_labels(labels, pair);
    std::printf("%-40s %10.2f %9.2f %9.2f %9.2f %9.2f %13.2f\n", entry.name.c_str(), s.consistent, s.labelled, s.scored,
                s.wrong_1, s.wrong_3, s.teacher_bad_3);
    sum_labelled += s.labelled;
    if (std::isfinite(s.wrong_3)) {
      sum_wrong_3 += s.wrong_3;
      sum_teacher += s.teacher_bad_3;
      ++with_truth;
    }
    if (!out.empty()) io::write_kitti_disparity((std::filesystem::path(out) / (entry.name + ".png")).string(), labels.disparity);
  }
  std::printf("mean: labels %.2f %% of pixels", sum_labelled / static_cast<double>(entries.size()));
  if (with_truth > 0)
    std::printf("; over the %d pairs with truth, %.2f %% of labels wrong by > 3 px (the teacher where its check passes: %.2f %%)",
                with_truth, sum_wrong_3 / with_truth, sum_teacher / with_truth);
  std::printf("\n");
  return 0;
}

}  // namespace matchboost::tools
