// `matchboost train`: learns the matching function (paper, "Training the classifier")
// from dataset folders with ground truth, with checkpoints that a killed run resumes
// from, and writes the model with its training configuration and loss curve inside.
#include "host/codebook/codebook.hpp"
#include "host/codebook/vocabularies.hpp"
#include "host/datasets/dataset.hpp"
#include "host/io/atomic_file.hpp"
#include "host/training/stump_fit.hpp"
#include "host/training/stump_usage.hpp"
#include "host/training/trainer.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "tools/mode_option.hpp"
#include "tools/pseudo_label_options.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <optional>
#include <cstdio>
#include <iostream>

namespace matchboost::tools {

namespace {

std::atomic<bool> g_stop_requested{false};
extern "C" void request_stop(int) { g_stop_requested = true; }


// "12m05s" style durations for the progress line.
std::string duration(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  return text;
}

}  // namespace

int run_train(std::span<char* const> args) {
  cli::ArgParser parser("train",
                        "Learn the matching classifier by GentleBoost on image pairs with ground truth: stereo\n"
                        "(positives x <-> x - d_gt, negatives farther than --margin from it), optical flow\n"
                        "(x <-> x + f_gt) or change detection (unchanged pixels match, changed ones do not).\n"
                        "Every round draws --dimensions random feature dimensions, fits a stump to each on all\n"
                        "samples through the integral images, and keeps the best. Ctrl-C (SIGINT) or SIGTERM\n"
                        "stops after the current round with a checkpoint; the same command resumes.");
  parser.option("mode", "stereo|flow|change", "stereo", "what the classifier matches");
  parser.option("data", "DIRS", "", "comma-separated dataset folders with ground truth (any layout `matchboost eval` reads)");
  parser.option("unlabelled", "DIRS", "",
                "stereo: comma-separated folders of pairs without ground truth (any layout `batch --dataset` reads;\n"
                "ground truth there is never read), labelled by census + SGM where it is confident (see\n"
                "`matchboost pseudo-labels`); alone or beside --data. One of the two is required");
  add_pseudo_label_options(parser);
  parser.option("scale", "F", "1", "resize images and ground truth by this factor before training");
  parser.option("codebooks", "FILE", "",
                "use these vocabularies (a `matchboost codebooks` file) instead of training them on the pairs");
  parser.option("words", "N", "512", "visual words per vocabulary when training them (paper: 512)");
  parser.option("samples-per-image", "N", "3000", "descriptors per image and type for k-means");
  parser.option("out", "MODEL", "", "model file to write (required)");
  parser.option("checkpoint", "FILE", "", "checkpoint file (default: MODEL.ckpt)");
  parser.option("checkpoint-every", "N", "100", "rounds between checkpoints");
  parser.option("loss-log", "FILE", "", "CSV of round, loss, seconds (default: MODEL.loss.csv)");
  parser.option("rounds", "M", "5000", "boosting rounds = stumps of the model");
  parser.option("dimensions", "K", "16", "random feature dimensions tried per round");
  parser.option("thresholds", "T", "64", "candidate thresholds per dimension (quantiles of the values)");
  parser.option("positives-per-pair", "N", "1000", "stereo/flow: positives drawn per pair (all, if fewer)");
  parser.option("negatives-per-positive", "N", "50", "stereo/flow: negatives per positive (paper: 50)");
  parser.option("margin", "PX", "2", "stereo/flow: a negative lies farther than this from the truth");
  parser.option("absolute", "F", "1", "share of drawn dimensions tested on |Phi1 - Phi2| instead of Phi1 - Phi2 (paper: the\n"
                "alternative when systematic errors are alike in both images)");
  parser.option("mean-share", "F", "", "share of drawn dimensions from the average features (the 17 texton responses and\n"
                "any fine channels), the rest from the bags of words (default: all five representations alike, as\n"
                "the paper draws)");
  parser.option("trim-weight", "F", "0",
                "weight trimming: fit each round's dimensions on the heaviest samples only, leaving out the\n"
                "lightest ones that carry at most this share of the weight (e.g. 0.01; 0: every sample)");
  parser.option("fine-channels", "SET", "none",
                "fine full-resolution channels beside the texton responses in the average features: none, lab (raw\n"
                "CIELab), censusWxH (the census bits of a W x H window, e.g. census5x5) or lab+censusWxH");
  parser.option("near-negatives", "F", "0", "stereo/flow: share of negatives drawn as near misses (0: all uniform)");
  parser.option("near-band", "PX", "10", "stereo/flow: near misses lie within --margin + this of the truth");
  parser.option("surface-negatives", "F", "0", "stereo: share of negatives at the disparity of another surface within\n"
                "--surface-reach of the pixel (where a depth edge is near: the fattening confusion)");
  parser.option("surface-reach", "PX", "24", "stereo: that surface's pixel lies within this many pixels, per axis");
  parser.option("flow-range", "R", "16", "flow: negatives' components in [-R, R]");
  parser.option("change-per-pair", "N", "20000", "change: pixels drawn per pair, either class");
  parser.flag("second-views", "stereo: also train on every pair seen from its second camera, mirrored, where the\n"
              "dataset has that view's disparity (Middlebury 2005/2006 disp5.png)");
  parser.option("cell", "N", "4", "bags of words: integral images sub-sampled N x N, rectangles in N-pixel cells (paper: 4)");
  parser.option("rectangles", "N", "200", "random rectangles per representation (paper: 200)");
  // The paper leaves the rectangles' extent open; these bound the random draw (see
  // host/model/random_model.hpp): an offset from the pixel and a size per axis.
  const model::RandomModelParams bounds;
  parser.option("rect-placement", "corner|centred", "corner",
                "what the rectangle offsets place: the top-left corner (rectangles lean right and down) or the\n"
                "centre (a set symmetric about the pixel)");
  parser.option("rect-sizes", "uniform|octaves", "uniform",
                "rectangle sides uniform in [1, max], or by octaves: [1], [2, 3], [4, 7], ... equally likely\n"
                "(about log-uniform, as many small rectangles as large)");
  parser.option("rect-offset-cells", "N", std::to_string(bounds.max_offset_cells),
                "bags of words: rectangle corners (or centres) within N cells of the pixel's cell");
  parser.option("rect-size-cells", "N", std::to_string(bounds.max_size_cells), "bags of words: rectangle sides of 1 to N cells");
  parser.option("rect-offset-px", "N", std::to_string(bounds.max_offset_pixels),
                "texton_mean: rectangle corners (or centres) within N pixels of the pixel");
  parser.option("rect-size-px", "N", std::to_string(bounds.max_size_pixels), "texton_mean: rectangle sides of 1 to N pixels");
  parser.option("rect-at-pixel", "F", "0",
                "share of rectangles centred on the pixel itself (with --rect-sizes octaves: 1 x 1, 3 x 3, ... at the\n"
                "pixel), the rest placed as --rect-placement says");
  parser.option("seed", "S", "1", "seed of rectangles, samples and feature draws");
  if (!parser.parse(args, std::cout)) return 0;

  const std::string out = parser.get("out");
  if (out.empty()) throw cli::UsageError("train: --out MODEL is required");
  std::vector<std::string> folders = cli::split_commas(parser.get("data"));
  std::erase(folders, std::string());
  std::vector<std::string> unlabelled_folders = cli::split_commas(parser.get("unlabelled"));
  std::erase(unlabelled_folders, std::string());
  if (folders.empty() && unlabelled_folders.empty()) throw cli::UsageError("train: --data DIRS or --unlabelled DIRS is required");
  const double scale = parser.get_double("scale");
  if (!(scale > 0.0)) throw cli::UsageError("train: --scale must be positive");
  const int checkpoint_every = parser.get_int("checkpoint-every");
  if (checkpoint_every < 1) throw cli::UsageError("train: --checkpoint-every must be at least 1");

  training::TrainConfig config;
  config.task = task_from_mode_option(parser);
  config.boost.rounds = parser.get_int("rounds");
  config.boost.dimensions_per_round = parser.get_int("dimensions");
  config.boost.max_thresholds = parser.get_int("thresholds");
  config.boost.seed = static_cast<std::uint64_t>(parser.get_int("seed"));
  config.sampling.seed = config.boost.seed;
  config.sampling.positives_per_pair = parser.get_int("positives-per-pair");
  config.sampling.negatives_per_positive = parser.get_int("negatives-per-positive");
  config.sampling.margin = parser.get_double("margin");
  config.sampling.near_fraction = parser.get_double("near-negatives");
  config.boost.absolute_fraction = parser.get_double("absolute");
  if (!parser.get("mean-share").empty()) config.boost.mean_share = parser.get_double("mean-share");
  config.boost.trim_weight = parser.get_double("trim-weight");
  if (!(config.boost.trim_weight >= 0.0 && config.boost.trim_weight < 1.0))
    throw cli::UsageError("train: --trim-weight must lie in [0, 1)");
  config.sampling.near_band = parser.get_int("near-band");
  config.sampling.surface_fraction = parser.get_double("surface-negatives");
  config.sampling.surface_reach = parser.get_int("surface-reach");
  config.sampling.flow_range = parser.get_int("flow-range");
  config.sampling.change_per_pair = parser.get_int("change-per-pair");
  config.cell = parser.get_int("cell");
  if (config.cell < 1) throw cli::UsageError("train: --cell must be at least 1");
  config.rectangles.rectangles_per_representation = parser.get_int("rectangles");
  using Placement = model::RandomModelParams::Placement;
  using Sizes = model::RandomModelParams::Sizes;
  config.rectangles.placement =
      parser.get_choice("rect-placement", {"corner", "centred"}) == 0 ? Placement::corner : Placement::centred;
  config.rectangles.sizes = parser.get_choice("rect-sizes", {"uniform", "octaves"}) == 0 ? Sizes::uniform : Sizes::octaves;
  config.rectangles.max_offset_cells = parser.get_int("rect-offset-cells");
  config.rectangles.max_size_cells = parser.get_int("rect-size-cells");
  config.rectangles.max_offset_pixels = parser.get_int("rect-offset-px");
  config.rectangles.max_size_pixels = parser.get_int("rect-size-px");
  config.rectangles.pixel_share = parser.get_double("rect-at-pixel");
  if (!(config.rectangles.pixel_share >= 0.0 && config.rectangles.pixel_share <= 1.0))
    throw cli::UsageError("train: --rect-at-pixel must lie in [0, 1]");
  try {
    config.fine = features::parse_fine_channels(parser.get("fine-channels"));
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("train: --fine-channels: ") + e.what());
  }
  if (config.rectangles.max_offset_cells < 0 || config.rectangles.max_offset_pixels < 0 ||
      config.rectangles.max_size_cells < 1 || config.rectangles.max_size_pixels < 1)
    throw cli::UsageError("train: rectangle offsets must be at least 0 and sizes at least 1");
  if (config.boost.rounds < 1 || config.boost.dimensions_per_round < 1 || config.boost.max_thresholds < 1 ||
      config.rectangles.rectangles_per_representation < 1)
    throw cli::UsageError("train: --rounds, --dimensions, --thresholds and --rectangles must be at least 1");
  if (config.boost.max_thresholds > training::kMaxThresholds)
    throw cli::UsageError("train: --thresholds must be at most " + std::to_string(training::kMaxThresholds));
  if (config.boost.mean_share && !(*config.boost.mean_share >= 0.0 && *config.boost.mean_share <= 1.0))
    throw cli::UsageError("train: --mean-share must lie in [0, 1]");

  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::vector<datasets::GroundTruthPair> pairs;
  const bool second_views = parser.is_set("second-views");
  if (second_views && config.task != datasets::Task::stereo)
    throw cli::UsageError("train: --second-views is for --mode stereo");
  if (!unlabelled_folders.empty() && config.task != datasets::Task::stereo)
    throw cli::UsageError("train: --unlabelled is for --mode stereo");
  std::optional<PseudoLabeller> labeller;
  if (!unlabelled_folders.empty()) labeller.emplace(parser, scale);
  else if (!parser.get("pseudo-teacher").empty()) throw cli::UsageError("train: --pseudo-teacher needs --unlabelled DIRS");
  std::string sources = parser.get("data");
  if (labeller)
    sources += (folders.empty() ? "" : " and ") + ("unlabelled " + parser.get("unlabelled") + " pseudo-labelled by " +
                                                  labeller->description());
  config.data = sources + " at scale " + parser.get("scale") + (second_views ? ", with second views" : "");
  for (const std::string& folder : folders)
    for (const datasets::PairEntry& e : datasets::list_pairs(folder, config.task)) {
      pairs.push_back(datasets::load_pair(e, config.task, scale));
      if (!second_views) continue;
      if (const std::optional<datasets::PairEntry> view = datasets::second_view(e))
        pairs.push_back(datasets::load_pair(*view, config.task, scale));
    }
  const std::size_t labelled_pairs = pairs.size();
  for (const std::string& folder : unlabelled_folders)
    for (datasets::PairEntry e : datasets::list_pairs(folder, config.task, datasets::Truth::optional)) {
      e.truth_path.clear();  // never read: the labels are the teacher's alone
      e.second_truth_path.clear();
      e.extra_paths.clear();
      datasets::GroundTruthPair pair = datasets::load_pair(e, config.task, scale);
      pair.disparity = labeller->label(pair.first, pair.second).disparity;
      const int labelled = cv::countNonZero(pair.disparity == pair.disparity);  // NaN != NaN
      std::printf("  pseudo-labels %-48s %5.1f %% of pixels (%.0f s)\n", e.name.c_str(),
                  100.0 * labelled / static_cast<double>(pair.disparity.total()), seconds());
      std::fflush(stdout);
      pairs.push_back(std::move(pair));
    }
  std::printf("train: %zu %s pairs with ground truth from %s, %zu pseudo-labelled from %s (scale %s)\n", labelled_pairs,
              parser.get("mode").c_str(), folders.empty() ? "-" : parser.get("data").c_str(), pairs.size() - labelled_pairs,
              unlabelled_folders.empty() ? "-" : parser.get("unlabelled").c_str(), parser.get("scale").c_str());
  std::vector<codebook::Codebook> codebooks;
  if (!parser.get("codebooks").empty()) {
    codebooks = codebook::load_codebooks(parser.get("codebooks"));
  } else {
    // Both images of every training pair, as `matchboost codebooks` would use them.
    codebook::VocabularyParams vocabulary;
    vocabulary.words = parser.get_int("words");
    vocabulary.samples_per_image = parser.get_int("samples-per-image");
    std::vector<codebook::VocabularyReport> reports;
    codebooks = codebook::train_vocabularies(
        2 * pairs.size(), [&](std::size_t i) { return i % 2 == 0 ? pairs[i / 2].first : pairs[i / 2].second; },
        vocabulary, {}, &reports);
    for (const codebook::VocabularyReport& r : reports)
      std::printf("  vocabulary %-8s %d words from %lld samples, %d k-means iterations, %.1f s\n", r.descriptor.c_str(),
                  vocabulary.words, r.samples, r.iterations, r.seconds);
    std::printf("  vocabularies trained (%.0f s)\n", seconds());
  }

  const std::string checkpoint = parser.get("checkpoint").empty() ? out + ".ckpt" : parser.get("checkpoint");
  const std::string loss_log = parser.get("loss-log").empty() ? out + ".loss.csv" : parser.get("loss-log");
  const bool terminal = isatty(fileno(stdout)) != 0;
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);

  std::vector<double> round_seconds;  // wall time at the end of each round of this process
  std::size_t first_round = 0;
  training::TrainCallbacks callbacks;
  callbacks.on_pair = [&](std::size_t done, std::size_t total) {
    if (terminal || done == total) {
      std::printf("%s  features and samples: %zu/%zu pairs (%.0f s)%s", terminal ? "\r" : "", done, total, seconds(),
                  done == total || !terminal ? "\n" : "");
      std::fflush(stdout);
    }
  };
  callbacks.on_round = [&](const training::BoostState& s) {
    if (round_seconds.empty()) first_round = s.stumps.size() - 1;
    round_seconds.push_back(seconds());
    const std::size_t round = s.stumps.size(), done_here = round - first_round;
    const double per_round = (round_seconds.back() - round_seconds.front()) / static_cast<double>(std::max<std::size_t>(1, done_here - 1));
    const double eta = per_round * static_cast<double>(static_cast<std::size_t>(config.boost.rounds) - round);
    const int width = 30, filled = static_cast<int>(width * static_cast<double>(round) / config.boost.rounds);
    if (terminal) {
      std::printf("\r  [%s%s] round %zu/%d  loss %.5f  ETA %s ", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                  std::string(static_cast<std::size_t>(width - filled), '.').c_str(), round, config.boost.rounds,
                  s.losses.back(), duration(eta).c_str());
      std::fflush(stdout);
    } else if (round % 100 == 0 || round == static_cast<std::size_t>(config.boost.rounds)) {
      std::printf("  round %zu/%d  loss %.5f  %.1f s  ETA %s\n", round, config.boost.rounds, s.losses.back(), seconds(),
                  duration(eta).c_str());
      std::fflush(stdout);
    }
  };
  const training::TrainRun run = training::train_matching_model(pairs, std::move(codebooks), config, checkpoint,
                                                                checkpoint_every, callbacks, [] { return g_stop_requested.load(); });
  if (terminal) std::printf("\n");
  if (run.positives > 0)
    std::printf("  %zu positives, %zu negatives%s\n", run.positives, run.negatives, run.resumed ? " (resumed from checkpoint)" : "");
  else
    std::printf("  taken from checkpoint %s, which is at or past round %d\n", checkpoint.c_str(), config.boost.rounds);

  // The loss curve: rounds of earlier processes (resumed) have no time of this process.
  std::string csv = "round,loss,seconds\n";
  for (std::size_t m = 0; m < run.losses.size(); ++m) {
    csv += std::to_string(m) + ',' + std::to_string(run.losses[m]) + ',';
    if (m > first_round && m - first_round - 1 < round_seconds.size()) csv += std::to_string(round_seconds[m - first_round - 1]);
    csv += '\n';
  }
  io::write_file_atomically(loss_log, std::span(reinterpret_cast<const unsigned char*>(csv.data()), csv.size()));

  if (g_stop_requested) {
    std::printf("train: stopped after round %zu; checkpoint %s (rerun the same command to resume)\n",
                run.model.stumps.size(), checkpoint.c_str());
    return 130;
  }
  model::save_model(out, run.model);
  const std::string picks = out + ".picks.csv";
  const std::string usage = training::stump_usage_csv(run.model);
  io::write_file_atomically(picks, std::span(reinterpret_cast<const unsigned char*>(usage.data()), usage.size()));
  std::printf("train: wrote %s (%zu stumps, final loss %.5f) in %.1f s; loss curve %s, picks per 100 rounds %s\n",
              out.c_str(), run.model.stumps.size(), run.losses.back(), seconds(), loss_log.c_str(), picks.c_str());
  return 0;
}

}  // namespace matchboost::tools
