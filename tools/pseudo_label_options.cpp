#include "tools/pseudo_label_options.hpp"

#include <cmath>
#include <string>

namespace matchboost::tools {

void add_pseudo_label_options(cli::ArgParser& parser) {
  parser.option("pseudo-max-disparity", "D", "191",
                "pseudo-labels: largest disparity of the pairs without ground truth, as stored (scaled with --scale;\n"
                "191: KITTI's usual range)");
  parser.option("pseudo-confidence", "pkr|lrd", "pkr",
                "pseudo-labels: the confidence measure read from census + SGM's aggregated costs: peak ratio or\n"
                "left-right difference (Hu & Mordohai 2012)");
  parser.option("pseudo-keep", "F", "0.5", "pseudo-labels: the most confident share of the left-right consistent pixels kept");
}

training::PseudoLabelParams pseudo_label_params(const cli::ArgParser& parser, double scale) {
  training::PseudoLabelParams params;
  const int stored = parser.get_int("pseudo-max-disparity");
  if (stored < 1) throw cli::UsageError(parser.command() + ": --pseudo-max-disparity must be at least 1");
  params.max_disparity = std::max(1, static_cast<int>(std::ceil(stored * scale)));
  const std::string& measure = parser.get("pseudo-confidence");
  const std::optional<training::Confidence> confidence = training::confidence_named(measure);
  if (!confidence) throw cli::UsageError(parser.command() + ": --pseudo-confidence is pkr or lrd, got '" + measure + "'");
  params.measure = *confidence;
  params.keep_share = parser.get_double("pseudo-keep");
  if (!(params.keep_share > 0.0 && params.keep_share <= 1.0))
    throw cli::UsageError(parser.command() + ": --pseudo-keep must lie in (0, 1]");
  return params;
}

std::string pseudo_label_text(const training::PseudoLabelParams& params) {
  return "census " + std::to_string(params.census.width) + "x" + std::to_string(params.census.height) + " + SGM (P1 " +
         std::to_string(params.penalties.p1) + ", P2 " + std::to_string(params.penalties.p2) + "), " +
         training::confidence_name(params.measure) + ", top " + std::to_string(std::lround(100.0 * params.keep_share)) +
         " %, d <= " + std::to_string(params.max_disparity);
}

}  // namespace matchboost::tools
