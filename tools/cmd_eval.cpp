// `matchboost eval`: a model (and, with --baselines, OpenCV's classical methods) run on
// every pair of a dataset folder and scored against its ground truth (docs/usage.md, "Evaluating").

#include "host/crf/flow_crf.hpp"
#include "host/flow/flow_refinement.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/datasets/dataset.hpp"
#include "host/datasets/scaling.hpp"
#include "host/evaluation/baselines.hpp"
#include "host/evaluation/metrics.hpp"
#include "host/pipeline/disparity.hpp"
#include "host/pipeline/match_pair.hpp"
#include "host/pipeline/volume_decisions.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "tools/regularisation_options.hpp"
#include "tools/matching.hpp"
#include "tools/mode_option.hpp"
#include "tools/score_table.hpp"
#include "tools/stereo_scoring.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

namespace matchboost::tools {

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point since) { return std::chrono::duration<double, std::milli>(Clock::now() - since).count(); }

// Added to the largest ground-truth disparity when the dataset states no range: ground
// truth is sparse (occlusions, unknown pixels), so the true largest disparity may lie a
// little above the largest known one.
constexpr int kDisparityMargin = 8;

struct EvalSettings {
  datasets::Task task = datasets::Task::stereo;
  std::string data, baseline_train;
  double scale = 1.0;
  bool stereo_full_size = false;  // --score-full-size
  bool baselines = false;
  std::optional<int> max_disparity;  // --max-disparity, else from the dataset
  MatchSpec flow;  // flow: the candidates
  evaluation::DisPreset dis_preset = evaluation::DisPreset::medium;
  // Stereo by default, flow with --crf: also score the regularised result; --crf-lrc its
  // left-right checked copy.
  Regularisation regularisation;
};


// The range at `match_scale` of the stored size, for `pair` read at `pair_scale` of it.
int pair_max_disparity(const EvalSettings& s, const datasets::PairEntry& entry, const datasets::GroundTruthPair& pair,
                       double match_scale, double pair_scale) {
  if (s.max_disparity) return *s.max_disparity;
  if (entry.max_disparity > 0) return static_cast<int>(std::ceil(entry.max_disparity * match_scale));
  double lo = 0, hi = 0;
  cv::minMaxIdx(pair.disparity, &lo, &hi, nullptr, nullptr, datasets::finite_mask(pair.disparity));
  return static_cast<int>(std::ceil(hi * match_scale / pair_scale)) + kDisparityMargin;
}

std::vector<ScoreColumn> columns(datasets::Task task) {
  if (task == datasets::Task::stereo) return stereo_score_columns();
  if (task == datasets::Task::flow) return {{"epe_all", false}, {"epe_noc", false}, {"fl_all", false}};
  return {{"accuracy", true},         {"recall_change", true},    {"recall_none", true}, {"mean_recall", true},
          {"precision_change", true}, {"precision_none", true}, {"mean_precision", true}, {"f1_change", true},
          {"iou_change", true},       {"kappa", false}};
}

std::vector<double> change_row(const evaluation::ChangeScores& s) {
  return {s.accuracy,         s.recall_change,  s.recall_none, s.mean_recall, s.precision_change,
          s.precision_none,   s.mean_precision, s.f1_change,   s.iou_change,  s.kappa};
}

std::vector<double> flow_row(const cv::Mat& flow, const datasets::GroundTruthPair& pair) {
  const evaluation::FlowScores s = evaluation::score_flow(flow, pair.flow, pair.nonoccluded);
  return {s.epe_all, s.epe_nonoccluded, s.fl_all};
}

// Flow with the refinement is scored at the frames' full size, whatever the matching
// scale: the ground truth is read at full size and the learned flow matched at --scale.
bool scores_at_full_size(const EvalSettings& s) {
  return (s.task == datasets::Task::flow && s.regularisation.refine.has_value()) ||
         (s.task == datasets::Task::stereo && s.stereo_full_size);
}

// The colour-difference threshold of the change baseline, from the training pairs.
int train_abs_diff_threshold(const EvalSettings& s) {
  if (s.baseline_train.empty())
    throw cli::UsageError("eval: --mode change --baselines needs --baseline-train DIR (the colour-difference threshold is "
                          "chosen on training pairs)");
  evaluation::AbsDiffThreshold histogram;
  for (const datasets::PairEntry& entry : datasets::list_pairs(s.baseline_train, datasets::Task::change)) {
    const datasets::GroundTruthPair pair = datasets::load_pair(entry, datasets::Task::change, s.scale);
    histogram.add(evaluation::colour_difference(pair.first, pair.second), pair.change);
  }
  const int threshold = histogram.best_threshold();
  std::printf("absdiff: threshold %d (of 765) maximises the mean per-class recall on %s: %.2f%%\n", threshold,
              s.baseline_train.c_str(), 100.0 * histogram.mean_recall(threshold));
  return threshold;
}

class Evaluation {
 public:
  Evaluation(const EvalSettings& settings, const Matcher& matcher)
      : s_(settings), matcher_(matcher), table_(datasets::task_name(settings.task),
                                                columns(settings.task)) {}

  void run(const std::vector<datasets::PairEntry>& entries) {
    const int threshold = s_.baselines && s_.task == datasets::Task::change ? train_abs_diff_threshold(s_) : 0;
    table_.print_header();
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const datasets::PairEntry& entry = entries[i];
      const datasets::GroundTruthPair pair = datasets::load_pair(entry, s_.task, scores_at_full_size(s_) ? 1.0 : s_.scale);
      std::fprintf(stderr, "eval: [%zu/%zu] %s (%s, %dx%d)\n", i + 1, entries.size(), entry.name.c_str(), entry.layout.c_str(),
                   pair.first.cols, pair.first.rows);
      if (s_.task == datasets::Task::stereo) stereo(entry, pair);
      if (s_.task == datasets::Task::flow) flow(pair);
      if (s_.task == datasets::Task::change) change(pair, threshold);
    }
    if (s_.task == datasets::Task::change) {
      // Pooled over every pixel of every pair: a per-pair recall is undefined where a
      // pair has no changed pixel.
      for (const auto& [method, counts] : change_counts_) table_.add_summary("pooled", method, change_row(evaluation::change_scores(counts)));
    } else {
      add_mean_rows(table_);
    }
  }

  const ScoreTable& table() const { return table_; }

 private:
  // With --score-full-size the pair is at its stored size: the model matches it at
  // --scale and its disparities are scored brought up to the truth's size; the baselines
  // match the stored size, their own.
  void stereo(const datasets::PairEntry& entry, const datasets::GroundTruthPair& pair) {
    const bool full = scores_at_full_size(s_);
    const MatchFrames frames = frames_for_matching(pair.first, pair.second, full ? s_.scale : 1.0);
    const double pair_scale = full ? 1.0 : s_.scale;  // what load_pair read it at
    const int d_max = pair_max_disparity(s_, entry, pair, s_.scale, pair_scale);
    const MatchResult r = match_pair(matcher_, frames.first, frames.second, stereo_spec(0, d_max), s_.regularisation);
    const StereoVolume volume{r.width, r.height, d_max + 1, 0, r.cost};
    const double unary_ms = r.timings.features_ms + r.timings.volume_ms;
    const evaluation::StereoTruth truth{pair.disparity, pair.nonoccluded, pair.near_discontinuities};
    const auto add = [&](const char* method, const cv::Mat& disparity, double ms) {
      add_disparity_row(table_, pair.name, method, full ? datasets::scale_disparity(disparity, pair.first.size()) : disparity,
                        truth, ms);
    };
    add_model_rows(table_, pair.name, volume, truth, unary_ms, full);
    if (r.crf) {
      // The planarity term's effect is the question the paper raises, so with planes on
      // the CRF also runs without them on the same volume ("model_crf_flat").
      if (s_.regularisation.crf->planarity) {
        CrfParams flat = *s_.regularisation.crf;
        flat.planarity = false;
        const auto start = Clock::now();
        const StereoCrfResult f = regularise_stereo(volume, frames.first, r.valid, flat, matcher_.context());
        add("model_crf_flat", f.disparity, unary_ms + elapsed_ms(start));
      }
      // The time of each: the unary's and the CRF's (with the left-right check, both views').
      add("model_crf", r.crf->disparity, unary_ms + r.crf_ms);
      if (s_.regularisation.left_right_check) add("model_crf_lrc", r.crf->left_right_checked, unary_ms + r.crf_ms);
    }
    if (!r.sgm_disparity.empty()) add("model_sgm", r.sgm_disparity, unary_ms + r.sgm_ms);
    const int baseline_d_max = full ? pair_max_disparity(s_, entry, pair, 1.0, 1.0) : d_max;
    if (s_.baselines) add_stereo_baseline_rows(table_, pair.name, pair.first, pair.second, baseline_d_max, truth);
  }

  void flow(const datasets::GroundTruthPair& pair) {
    // With the refinement the pair is at full size: match it at --scale, score every
    // flow at full size (the coarse ones upsampled).
    const MatchFrames frames = frames_for_matching(pair.first, pair.second, scores_at_full_size(s_) ? s_.scale : 1.0);
    const MatchResult r = match_pair(matcher_, frames.first, frames.second, s_.flow,
                                     s_.regularisation, {}, frames.as_read);
    const auto at_truth = [&](const cv::Mat& flow) { return resize_flow(flow, pair.flow.size()); };
    const double unary_ms = r.timings.features_ms + r.timings.volume_ms;
    table_.add(pair.name, "model", flow_row(at_truth(r.flow), pair), unary_ms + r.fusion_ms + r.sgm_ms);
    if (r.crf) table_.add(pair.name, "model_crf", flow_row(at_truth(r.crf->flow), pair), unary_ms + r.fusion_ms + r.crf_ms);
    if (!r.refined_flow.empty())
      table_.add(pair.name, "model_refined", flow_row(r.refined_flow, pair),
                 unary_ms + r.fusion_ms + r.sgm_ms + r.crf_ms + r.refine_ms);
    if (!r.fused_flow.empty())
      table_.add(pair.name, "model_dis_fused", flow_row(r.fused_flow, pair),
                 unary_ms + r.fusion_ms + r.sgm_ms + r.crf_ms + r.refine_ms + r.dis_ms + r.proposal_fusion_ms);
    if (!s_.baselines) return;
    auto start = Clock::now();
    const cv::Mat dis = evaluation::dis_flow(pair.first, pair.second, s_.dis_preset);
    const std::string dis_name =
        s_.dis_preset == evaluation::DisPreset::medium ? "dis" : std::string("dis_") + evaluation::dis_preset_name(s_.dis_preset);
    table_.add(pair.name, dis_name, flow_row(dis, pair), elapsed_ms(start));
    start = Clock::now();
    const cv::Mat farneback = evaluation::farneback_flow(pair.first, pair.second);
    table_.add(pair.name, "farneback", flow_row(farneback, pair), elapsed_ms(start));
  }

  void change(const datasets::GroundTruthPair& pair, int threshold) {
    const MatchResult r = match_pair(matcher_, pair.first, pair.second, change_spec(), s_.regularisation);
    const double unary_ms = r.timings.features_ms + r.timings.volume_ms;
    add_change(pair, "model", r.change > 0.5, unary_ms);
    if (r.crf) add_change(pair, "model_crf", r.crf->change > 0.5f, unary_ms + r.crf_ms);
    if (!s_.baselines) return;
    const auto start = Clock::now();
    const cv::Mat absdiff = evaluation::threshold_difference(evaluation::colour_difference(pair.first, pair.second), threshold);
    add_change(pair, "absdiff", absdiff, elapsed_ms(start));
    const auto cva_start = Clock::now();
    const cv::Mat cva = evaluation::change_vector_otsu(pair.first, pair.second);
    add_change(pair, "cva_otsu", cva, elapsed_ms(cva_start));
  }

  void add_change(const datasets::GroundTruthPair& pair, const std::string& method, const cv::Mat& predicted, double ms) {
    const evaluation::ChangeCounts counts = evaluation::count_change(predicted, pair.change);
    table_.add(pair.name, method, change_row(evaluation::change_scores(counts)), ms);
    auto it = std::find_if(change_counts_.begin(), change_counts_.end(), [&](const auto& m) { return m.first == method; });
    if (it == change_counts_.end()) change_counts_.emplace_back(method, counts);
    else it->second += counts;
  }

  const EvalSettings& s_;
  const Matcher& matcher_;
  ScoreTable table_;
  std::vector<std::pair<std::string, evaluation::ChangeCounts>> change_counts_;
};

}  // namespace

int run_eval(std::span<char* const> args) {
  cli::ArgParser parser("eval",
                        "Runs a model on every pair of a dataset folder (any layout of ../shared/data/README.md,\n"
                        "found by walking the folder) and prints the standard error measures per pair and method,\n"
                        "then their mean. Stereo: bad-1/2/3/4 px rates on non-occluded and on all known pixels (and\n"
                        "near depth discontinuities, where the dataset marks them: Middlebury v2 disc.png), mean\n"
                        "absolute error, of the unary winner-take-all ('model'; 'model_lrc' with the pixels that\n"
                        "fail inverse matching as holes); holes filled as the KITTI devkit does. Flow: end-point\n"
                        "error over all known and non-occluded pixels and KITTI's Fl (% of pixels off by > 3 px\n"
                        "and > 5 %) of the winner-take-all flow ('model') and, by default, of it refined to full\n"
                        "size ('model_refined'), all scored at full size (--no-refine: at the --scale size). Change: accuracy, per-class recall and precision,\n"
                        "the change class's F1 and IoU and Cohen's kappa of P(change) > 0.5, pooled over all\n"
                        "pixels. --baselines adds census + SGM, StereoSGBM and StereoBM, DIS and Farnebäck flow, or a\n"
                        "thresholded colour difference and change-vector analysis with Otsu's threshold.\n"
                        "Stereo is regularised as `stereo` regularises it: 'model_sgm', the learned cost fused with census through SGM\n"
                        "(--no-sgm leaves it out), and 'model_crf' (with planarity also 'model_crf_flat', the CRF\n"
                        "without planes; --no-crf leaves it out); --crf-lrc adds the CRF's left-right check\n"
                        "('model_crf_lrc', unconfirmed pixels as holes). Flow --crf adds the regularised flow\n"
                        "('model_crf'; the CRF over the candidate vectors, no planes), change --crf the change map\n"
                        "after the two-label CRF ('model_crf').");
  parser.option("mode", "stereo|flow|change", "stereo", "the problem");
  parser.option("data", "DIR", "", "dataset folder (required)");
  parser.option("model", "FILE", "", "classifier model (required)");
  parser.option("scale", "F", "auto",
                "resize images and ground truth by F (disparities and flow times F); flow with the refinement:\n"
                "the matching scale, scored at full size; auto: the scale the model was trained at, else 1");
  parser.flag("score-full-size",
              "stereo: read the pairs at their stored size, match them at --scale and score the disparities brought\n"
              "up to it (nearest, times 1 / --scale); the baselines match the stored size");
  parser.option("dis-preset", "ultrafast|fast|medium", "medium", "flow --baselines: DIS's preset");
  parser.flag("baselines", "also run and score the OpenCV baselines on the same pairs");
  parser.option("baseline-train", "DIR", "", "change --baselines: training pairs the colour-difference threshold is chosen on");
  add_path_options(parser);
  parser.option("max-disparity", "D", "auto",
                "largest disparity at the --scale size; auto: the dataset's (middlebury_v2 info.txt, 2014 ndisp)\n"
                "scaled, else ceil(largest ground truth) + 8");
  add_flow_range_options(parser);
  parser.option("json", "FILE", "", "also write the rows as JSON Lines");
  add_regularisation_options(parser);
  if (!parser.parse(args, std::cout)) return 0;

  EvalSettings s;
  s.task = task_from_mode_option(parser);
  s.data = parser.get("data");
  s.baseline_train = parser.get("baseline-train");
  s.stereo_full_size = parser.is_set("score-full-size");
  if (s.stereo_full_size && s.task != datasets::Task::stereo) throw cli::UsageError("eval: --score-full-size is for --mode stereo");
  s.baselines = parser.is_set("baselines");
  s.dis_preset = static_cast<evaluation::DisPreset>(parser.get_choice("dis-preset", {"ultrafast", "fast", "medium"}));
  if (s.data.empty()) throw cli::UsageError("eval: --data DIR is required");
  if (parser.get("model").empty()) throw cli::UsageError("eval: --model FILE is required");
  model::Model model = model::load_model(parser.get("model"));
  s.scale = scale_from_options(parser, model);
  if (s.task == datasets::Task::flow) s.flow = spec_from_options(parser, s.task, model);
  if (parser.get("max-disparity") != "auto") {
    s.max_disparity = parser.get_int("max-disparity");
    if (*s.max_disparity < 0) throw cli::UsageError("eval: --max-disparity must be >= 0");
  }
  s.regularisation = regularisation_from_options(parser, s.task);

  const std::vector<datasets::PairEntry> entries = datasets::list_pairs(s.data, s.task);
  const PathChoice path = choose_and_announce_path(path_request_from_options(parser), "eval");
  const MatcherOptions options = matcher_options(path);
  const Matcher matcher(std::move(model), options);
  std::printf("eval: %zu %s pairs in %s, model %s (%zu stumps), path %s, scale %g\n", entries.size(),
              parser.get("mode").c_str(), s.data.c_str(), parser.get("model").c_str(), matcher.model().stumps.size(),
              compute_path_name(options.path), s.scale);
  if (matcher.context()) std::printf("  device: %s\n", matcher.context()->info().describe().c_str());

  Evaluation evaluation(s, matcher);
  evaluation.run(entries);
  if (!parser.get("json").empty()) evaluation.table().write_json_lines(parser.get("json"));
  return 0;
}

}  // namespace matchboost::tools
