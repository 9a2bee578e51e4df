#include "tools/regularisation_options.hpp"

#include "host/crf/change_crf.hpp"
#include "host/crf/flow_crf.hpp"
#include "host/flow/flow_sgm.hpp"
#include "host/sgm/sgm_stereo.hpp"

#include <sstream>

namespace matchboost::tools {

namespace {

float positive(const cli::ArgParser& parser, const std::string& name) {
  const double v = parser.get_double(name);
  if (!(v > 0.0)) throw cli::UsageError("--" + name + " must be positive, got " + parser.get(name));
  return static_cast<float>(v);
}

std::string number(float v) {
  std::ostringstream text;
  text << v;
  return text.str();
}

}  // namespace

void add_regularisation_options(cli::ArgParser& parser, std::optional<Task> task) {
  const CrfParams d;
  const bool stereo = task == Task::stereo, flow = task == Task::flow, change = task == Task::change;
  const std::string outputs = flow     ? "flow_crf.flo, preview_crf.png"
                              : stereo ? "disparity_crf.pfm, confidence.png, preview_crf.png"
                              : change ? "change_crf.png, change_crf_mask.png"
                                       : "stereo: disparity_crf.pfm, confidence.png, preview_crf.png; "
                                         "flow: flow_crf.flo, preview_crf.png; change: change_crf.png, change_crf_mask.png";
  const std::string when = stereo ? " (the default)" : flow || change ? "" : " (the default for stereo)";
  parser.flag("crf", "regularise with the fully connected CRF" + when + "; writes " + outputs);
  parser.flag("no-crf", std::string("no regularisation") +
                            (flow || change ? " (the default)" : stereo ? "" : " (the default for flow and change)"));
  parser.option("crf-sigma-app", "S", number(d.sigma_app), "CRF colour kernel width, 8-bit units");
  parser.option("crf-sigma-loc", "S", number(d.sigma_loc), "CRF spatial kernel width, pixels");
  parser.option("crf-sigma-pln", "S", "auto",
                "CRF label-compatibility width: disparities (stereo), grid steps (flow), labels (change); auto: " +
                    number(d.sigma_pln) + ", for change " + number(change_crf_defaults().sigma_pln));
  parser.option("crf-weight", "W", "auto",
                "CRF pairwise weight, in unary energy units (unary = 2 x cost); auto: " + number(d.weight) +
                    " for stereo, " + number(flow_crf_defaults().weight) + " for flow, " +
                    number(change_crf_defaults().weight) + " for change");
  parser.option("crf-iterations", "N", std::to_string(d.iterations),
                "CRF mean-field iterations at most (stops earlier once marginals move < " + number(d.convergence) + ")");
  parser.option("crf-planarity", "on|off", d.planarity ? "on" : "off",
                "stereo: CRF label compatibility around each pixel's RANSAC local plane (on) or around its own\n"
                "disparity (off: plain Gaussian compatibility); see docs/models.md for the measured effect");
  parser.flag("crf-lrc", "stereo: also regularise the right view and keep the CRF disparities its CRF confirms\n"
              "within 1 px (left-right check; twice the CRF's time)");
  if (change) return;
  if (!stereo) {
    const std::string which = flow ? "" : "flow: ";
    parser.flag("refine", which + "refine the learned flow to the frames' full size, coarse to fine by variational\n"
                "refinement (the default); writes flow.flo, flow.png (KITTI), preview.png at that size and the\n"
                "learned flow as flow_coarse.flo, valid_coarse.png, preview_coarse.png (flow_crf_coarse.flo ...)");
    parser.flag("no-refine", which + "the learned flow only, at the matching scale (flow.flo, valid.png, preview.png)");
    parser.flag("dis-fusion", which + "fuse the refined flow pixel by pixel with OpenCV's DIS (MEDIUM) flow, keeping the\n"
                "vector of least warping error, and refine once more (the default); writes flow_learned.flo,\n"
                "preview_learned.png (the learned flow refined) and fusion_choice.png (255: DIS's vector)");
    parser.flag("no-dis-fusion", which + "no DIS fusion: flow.flo is the learned flow refined");
    const FlowRefinementParams r;
    parser.option("refine-smoothness", "A", number(r.alpha), which + "the refinement's smoothness weight (alpha)");
    parser.option("refine-iterations", "N", std::to_string(r.fixed_point_iterations),
                  which + "the refinement's fixed-point iterations at each scale");
    parser.option("flow-fusion", "L", number(FlowCensusFusion{}.learned_share),
                  which + "the learned cost's share in the cost the flow is decided on (winner-take-all, inverse\n"
                  "matching, CRF), the rest a 9 x 7 census cost over the same candidates (1: the learned cost alone)");
  }
  const FusedSgmParams s;
  const FlowSgmParams f;
  const std::string sgm = stereo ? "semi-global matching of the learned cost fused with a census cost (the default); writes\n"
                                   "disparity_sgm.pfm, preview_sgm.png"
                          : flow ? "semi-global matching over the grid of candidate vectors of the cost the flow is decided\n"
                                   "on (the default): the winner-take-all and inverse matching read the aggregated cost"
                                 : "semi-global matching (the default for stereo and flow). Stereo: of the learned cost fused\n"
                                   "with a census cost, writes disparity_sgm.pfm, preview_sgm.png; flow: over the grid of candidate\n"
                                   "vectors of the cost the flow is decided on, before the winner-take-all";
  parser.flag("sgm", sgm);
  parser.flag("no-sgm", "no SGM");
  parser.option("sgm-p1", "P", "auto",
                "SGM's penalty of a one-label step (a disparity; a grid step of the flow vector), on the 0..254 cost\n"
                "scale; auto: " + std::to_string(s.penalties.p1) + " for stereo, " + std::to_string(f.penalties.p1) + " for flow");
  parser.option("sgm-p2", "P", "auto",
                "SGM's penalty of a larger step, divided by the intensity step along the path (at least P1); auto: " +
                    std::to_string(s.penalties.p2) + " for stereo, " + std::to_string(f.penalties.p2) + " for flow");
  if (flow) return;
  parser.option("sgm-fusion", "L", number(s.learned_share),
                std::string(stereo ? "" : "stereo: ") +
                    "the learned cost's share in SGM's cost, the rest census (1: the learned cost alone)");
}

Regularisation regularisation_from_options(const cli::ArgParser& parser, Task task) {
  if (parser.is_set("crf") && parser.is_set("no-crf")) throw cli::UsageError("--crf and --no-crf exclude each other");
  Regularisation regularisation = default_regularisation(task);
  CrfParams p = task == Task::flow ? flow_crf_defaults() : task == Task::change ? change_crf_defaults() : CrfParams{};
  if (parser.get("crf-weight") != "auto") p.weight = positive(parser, "crf-weight");
  p.sigma_app = positive(parser, "crf-sigma-app");
  p.sigma_loc = positive(parser, "crf-sigma-loc");
  if (parser.get("crf-sigma-pln") != "auto") p.sigma_pln = positive(parser, "crf-sigma-pln");
  p.iterations = parser.get_int("crf-iterations");
  if (p.iterations < 0) throw cli::UsageError("--crf-iterations must be >= 0");
  p.planarity = parser.get_choice("crf-planarity", {"off", "on"}) == 1;
  const bool left_right_check = parser.is_set("crf-lrc");
  if (task != Task::stereo && p.planarity)
    throw cli::UsageError(std::string("--crf-planarity on: local planes are for stereo disparities, not ") +
                          (task == Task::flow ? "flow vectors" : "change"));
  if (task != Task::stereo && left_right_check) throw cli::UsageError("--crf-lrc is a stereo check");

  if (parser.is_set("crf")) {
    regularisation.crf = p;
  } else if (parser.is_set("no-crf")) {
    regularisation.crf.reset();
  } else if (regularisation.crf) {
    regularisation.crf = p;
  }
  if (left_right_check && !regularisation.crf)
    throw cli::UsageError("--crf-lrc checks the CRF's result: it needs the CRF on");
  regularisation.left_right_check = left_right_check;
  if (parser.has("refine")) {
    if (parser.is_set("refine") && parser.is_set("no-refine"))
      throw cli::UsageError("--refine and --no-refine exclude each other");
    FlowRefinementParams refine;
    refine.alpha = positive(parser, "refine-smoothness");
    refine.fixed_point_iterations = parser.get_int("refine-iterations");
    if (refine.fixed_point_iterations < 1) throw cli::UsageError("--refine-iterations must be at least 1");
    if (parser.is_set("refine")) {
      if (task != Task::flow) throw cli::UsageError(parser.command() + ": --refine is for --mode flow");
      regularisation.refine = refine;
    } else if (parser.is_set("no-refine")) {
      regularisation.refine.reset();
    } else if (regularisation.refine) {
      regularisation.refine = refine;
    }
    if (parser.is_set("dis-fusion") && parser.is_set("no-dis-fusion"))
      throw cli::UsageError("--dis-fusion and --no-dis-fusion exclude each other");
    if (parser.is_set("dis-fusion")) {
      if (task != Task::flow) throw cli::UsageError(parser.command() + ": --dis-fusion is for --mode flow");
      if (!regularisation.refine) throw cli::UsageError("--dis-fusion fuses the refined flow: it needs the refinement");
      regularisation.dis_fusion = FlowProposalFusion{};
    } else if (parser.is_set("no-dis-fusion") || !regularisation.refine) {
      regularisation.dis_fusion.reset();
    }
  }
  if (parser.has("flow-fusion")) {
    const double share = parser.get_double("flow-fusion");
    if (!(share >= 0.0 && share <= 1.0)) throw cli::UsageError("--flow-fusion must lie in [0, 1]");
    if (task == Task::flow)
      regularisation.census_fusion =
          share < 1.0 ? std::optional(FlowCensusFusion{static_cast<float>(share), {}}) : std::nullopt;
    else if (parser.is_set("flow-fusion"))
      throw cli::UsageError(parser.command() + ": --flow-fusion is for --mode flow");
  }
  if (!parser.has("sgm")) return regularisation;

  if (parser.is_set("sgm") && parser.is_set("no-sgm")) throw cli::UsageError("--sgm and --no-sgm exclude each other");
  if (task == Task::change && parser.is_set("sgm")) throw cli::UsageError(parser.command() + ": --sgm is for stereo and flow");
  SgmParams penalties = task == Task::flow ? FlowSgmParams{}.penalties : FusedSgmParams{}.penalties;
  if (parser.get("sgm-p1") != "auto") penalties.p1 = parser.get_int("sgm-p1");
  if (parser.get("sgm-p2") != "auto") penalties.p2 = parser.get_int("sgm-p2");
  if (penalties.p1 < 0 || penalties.p2 < penalties.p1 || penalties.p2 > 7936)
    throw cli::UsageError("the SGM penalties need 0 <= --sgm-p1 <= --sgm-p2 <= 7936");
  const bool on = parser.is_set("sgm") || (!parser.is_set("no-sgm") && (regularisation.sgm || regularisation.flow_sgm));
  regularisation.sgm.reset();
  regularisation.flow_sgm.reset();
  if (task == Task::flow) {
    if (parser.has("sgm-fusion") && parser.is_set("sgm-fusion"))
      throw cli::UsageError(parser.command() + ": --sgm-fusion is for stereo (flow's census share: --flow-fusion)");
    if (on) regularisation.flow_sgm = FlowSgmParams{penalties};
    return regularisation;
  }
  FusedSgmParams fused;
  fused.penalties = penalties;
  fused.learned_share = static_cast<float>(parser.get_double("sgm-fusion"));
  if (!(fused.learned_share >= 0.0f && fused.learned_share <= 1.0f)) throw cli::UsageError("--sgm-fusion must lie in [0, 1]");
  if (on && task == Task::stereo) regularisation.sgm = fused;
  return regularisation;
}

}  // namespace matchboost::tools
