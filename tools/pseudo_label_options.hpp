#pragma once
// Pseudo-labelling pairs without ground truth, one set of options for `train
// --unlabelled` and `pseudo-labels`: the teacher (census + SGM, or a model's cost fused
// with census through SGM), its range, the confidence measure and the share kept.

#include "host/pipeline/matcher.hpp"
#include "host/sgm/sgm_stereo.hpp"
#include "host/training/pseudo_labels.hpp"
#include "tools/cli.hpp"

#include <memory>
#include <string>

namespace matchboost::tools {

void add_pseudo_label_options(cli::ArgParser& parser);

class PseudoLabeller {
 public:
  // From the options, for pairs read at `scale` (the largest disparity is given at the
  // stored size); UsageError, naming the command, for values out of range. A
  // --pseudo-teacher model is loaded here and matched where the default path rule says.
  PseudoLabeller(const cli::ArgParser& parser, double scale);
  ~PseudoLabeller();

  training::PseudoLabels label(const cv::Mat& left, const cv::Mat& right) const;
  // "census 9x7 + SGM (P1 10, P2 120), pkr, top 50 %, d <= 191", or with a teacher
  // "MODEL fused 0.75 with census 9x7 + SGM (P1 40, P2 480), ...": what a model was
  // trained on, for its record.
  std::string description() const;

 private:
  training::PseudoLabelParams params_;
  std::string teacher_path_;
  std::unique_ptr<Matcher> teacher_;  // null: census + SGM teaches
  FusedSgmParams fused_;
};

}  // namespace matchboost::tools
