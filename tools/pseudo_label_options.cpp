#include "tools/pseudo_label_options.hpp"

#include "host/model/model.hpp"
#include "host/pipeline/match_spec.hpp"

#include <cmath>
#include <string>

namespace matchboost::tools {

void add_pseudo_label_options(cli::ArgParser& parser) {
  parser.option("pseudo-max-disparity", "D", "191",
                "pseudo-labels: largest disparity of the pairs without ground truth, as stored (scaled with --scale;\n"
                "191: KITTI's usual range)");
  parser.option("pseudo-confidence", "pkr|lrd", "pkr",
                "pseudo-labels: the confidence measure read from the teacher's aggregated SGM costs: peak ratio or\n"
                "left-right difference (Hu & Mordohai 2012)");
  parser.option("pseudo-keep", "F", "0.5", "pseudo-labels: the most confident share of the left-right consistent pixels kept");
  parser.option("pseudo-teacher", "MODEL", "",
                "pseudo-labels: a model whose cost, fused with census through SGM as `stereo` fuses it, labels the\n"
                "pairs instead of census + SGM alone (e.g. the model trained on the first labels: iterating)");
}

PseudoLabeller::PseudoLabeller(const cli::ArgParser& parser, double scale) {
  const int stored = parser.get_int("pseudo-max-disparity");
  if (stored < 1) throw cli::UsageError(parser.command() + ": --pseudo-max-disparity must be at least 1");
  params_.max_disparity = std::max(1, static_cast<int>(std::ceil(stored * scale)));
  const std::string& measure = parser.get("pseudo-confidence");
  const std::optional<training::Confidence> confidence = training::confidence_named(measure);
  if (!confidence) throw cli::UsageError(parser.command() + ": --pseudo-confidence is pkr or lrd, got '" + measure + "'");
  params_.measure = *confidence;
  params_.keep_share = parser.get_double("pseudo-keep");
  if (!(params_.keep_share > 0.0 && params_.keep_share <= 1.0))
    throw cli::UsageError(parser.command() + ": --pseudo-keep must lie in (0, 1]");
  teacher_path_ = parser.get("pseudo-teacher");
  if (!teacher_path_.empty())
    teacher_ = std::make_unique<Matcher>(model::load_model(teacher_path_), matcher_options(choose_compute_path({})));
}

PseudoLabeller::~PseudoLabeller() = default;

training::PseudoLabels PseudoLabeller::label(const cv::Mat& left, const cv::Mat& right) const {
  if (!teacher_) return training::pseudo_labels(left, right, params_);
  const int disparities = params_.max_disparity + 1;
  const std::vector<float> learned = teacher_->cost_volume(left, right, stereo_spec(0, params_.max_disparity).candidates);
  return training::pseudo_labels_from_cost(fused_sgm_cost(learned, left, right, 0, disparities, fused_), left,
                                           fused_.penalties, params_);
}

std::string PseudoLabeller::description() const {
  const auto window = [](const CensusWindow& w) { return std::to_string(w.width) + "x" + std::to_string(w.height); };
  const auto penalties = [](const SgmParams& p) {
    return "(P1 " + std::to_string(p.p1) + ", P2 " + std::to_string(p.p2) + ")";
  };
  const std::string teacher =
      teacher_ ? teacher_path_ + " fused " + std::to_string(fused_.learned_share).substr(0, 4) + " with census " +
                     window(fused_.census) + " + SGM " + penalties(fused_.penalties)
               : "census " + window(params_.census) + " + SGM " + penalties(params_.penalties);
  return teacher + ", " + training::confidence_name(params_.measure) + ", top " +
         std::to_string(std::lround(100.0 * params_.keep_share)) + " %, d <= " + std::to_string(params_.max_disparity);
}

}  // namespace matchboost::tools
