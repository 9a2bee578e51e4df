#include "host/match_outputs.hpp"

#include "host/crf/flow_crf.hpp"
#include "host/crf/stereo_crf.hpp"
#include "host/disparity.hpp"
#include "host/io/atomic_file.hpp"
#include "host/io/flo.hpp"
#include "host/io/kitti_png.hpp"
#include "host/io/pfm.hpp"
#include "host/io/png_bytes.hpp"
#include "host/io/preview.hpp"
#include "host/json_writer.hpp"
#include "host/volume_decisions.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace matchboost {

namespace {

namespace fs = std::filesystem;

std::string shape_json(const std::vector<std::size_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ',';
    out += std::to_string(shape[i]);
  }
  return out + "]";
}

std::string number_json(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

std::string sidecar_json(const MatchSpec& spec, const OutputSettings& settings, const MatchProvenance& provenance,
                         const std::vector<std::size_t>& shape) {
  return "{\"mode\":" + JsonObject::quote(spec.mode) + ",\"left\":" + JsonObject::quote(provenance.left_path) +
         ",\"right\":" + JsonObject::quote(provenance.right_path) + ",\"scale\":" + number_json(provenance.scale) +
         ",\"model\":" + JsonObject::quote(provenance.model_path) +
         ",\"model_hash\":" + JsonObject::quote(provenance.model_hash) + "," + spec.candidate_json +
         ",\"shape\":" + shape_json(shape) + ",\"dtype\":" + JsonObject::quote(dtype_name(settings.dtype)) +
         ",\"volume_written\":" + (settings.write_volume ? "true" : "false") +
         ",\"path\":" + JsonObject::quote(compute_path_name(provenance.path)) +
         ",\"path_reason\":" + JsonObject::quote(provenance.path_reason) +
         ",\"value\":\"cost = -H, the negated classifier response; lower is a better match; "
         "NaN where the candidate leaves the second image\"}\n";
}

// "; CRF (vulkan): 5 mean-field iterations in 800 ms (the first 320, then 120 each)".
// The first iteration is timed apart: it also faults in the lattice's buffers, which on
// a large image can cost several later iterations.
std::string crf_summary(const MeanFieldResult& mf, const vk::Context* device) {
  double later_ms = 0.0;
  for (std::size_t i = 1; i < mf.iteration_ms.size(); ++i) later_ms += mf.iteration_ms[i];
  const double first_ms = mf.iteration_ms.empty() ? 0.0 : mf.iteration_ms.front();
  char text[96], later[64] = "";
  std::snprintf(text, sizeof text, "; CRF (%s): %d mean-field iterations in %.0f ms", device ? "vulkan" : "CPU reference",
                mf.iterations, first_ms + later_ms);
  if (mf.iteration_ms.size() > 1)
    std::snprintf(later, sizeof later, " (the first %.0f, then %.0f each)", first_ms,
                  later_ms / static_cast<double>(mf.iteration_ms.size() - 1));
  return std::string(text) + later;
}

std::string write_stereo(const std::string& out, const MatchSpec& spec, const OutputSettings& settings,
                         const vk::Context* device, const cv::Mat& first, const cv::Mat& second,
                         std::span<const float> cost) {
  const StereoVolume volume{first.cols, first.rows, spec.d_max - spec.d_min + 1, spec.d_min, cost};
  const cv::Mat disparity = winner_take_all(volume), valid = inverse_match_valid(volume);
  io::write_pfm(out + "/disparity.pfm", disparity);
  cv::Mat kitti = disparity.clone();
  kitti.setTo(std::numeric_limits<float>::quiet_NaN(), valid == 0);  // KITTI: 0 = invalid
  io::write_kitti_disparity(out + "/disparity.png", kitti);
  io::write_png(out + "/valid.png", valid);
  io::write_png(out + "/preview.png", io::colourise_disparity(disparity, static_cast<float>(spec.d_min),
                                                              static_cast<float>(spec.d_max)));
  char text[160];
  std::snprintf(text, sizeof text, "%.1f%% of pixels pass inverse matching",
                100.0 * cv::countNonZero(valid) / static_cast<double>(valid.total()));
  std::string summary = text;
  if (settings.crf) {
    const StereoCrfResult regularised = regularise_stereo(volume, first, valid, *settings.crf, device);
    write_stereo_crf_outputs(out, regularised, spec.d_min, spec.d_max);
    summary += crf_summary(regularised.mean_field, device);
    if (settings.crf_left_right_check) {
      const cv::Mat checked = consistent_disparity(regularised.disparity,
                                                   regularise_stereo_right_view(volume, second, *settings.crf, device));
      io::write_pfm(out + "/disparity_crf_lrc.pfm", checked);
      std::snprintf(text, sizeof text, "; %.1f%% of the CRF's disparities confirmed by the right view's CRF",
                    100.0 * cv::countNonZero(checked == checked) / static_cast<double>(checked.total()));
      summary += text;
    }
  }
  return summary;
}

std::string write_flow(const std::string& out, const MatchSpec& spec, const OutputSettings& settings,
                       const vk::Context* device, const cv::Mat& first, std::span<const float> cost) {
  const auto scale = static_cast<float>(std::max(spec.flow_range, 1));
  const cv::Mat flow = flow_winner_take_all(cost, first.cols, first.rows, spec.candidates);
  const cv::Mat valid = flow_inverse_match_valid(cost, first.cols, first.rows, spec.candidates);
  io::write_flo(out + "/flow.flo", flow);
  io::write_png(out + "/valid.png", valid);
  io::write_png(out + "/preview.png", io::colourise_flow(flow, scale));
  char text[96];
  std::snprintf(text, sizeof text, "winner-take-all flow written, %.1f%% of pixels pass inverse matching",
                100.0 * cv::countNonZero(valid) / static_cast<double>(valid.total()));
  if (!settings.crf) return text;
  const FlowCrfResult regularised = regularise_flow(cost, first, spec.candidates, valid, *settings.crf, device);
  io::write_flo(out + "/flow_crf.flo", regularised.flow);
  io::write_png(out + "/preview_crf.png", io::colourise_flow(regularised.flow, scale));
  return text + crf_summary(regularised.mean_field, device);
}

std::string write_change(const std::string& out, int width, int height, std::span<const float> cost) {
  cv::Mat change;
  change_probability(cost, width, height).convertTo(change, CV_8UC1, 255.0);
  io::write_png(out + "/change.png", change);
  cv::Mat colour;
  cv::applyColorMap(change, colour, cv::COLORMAP_INFERNO);
  io::write_png(out + "/preview.png", colour);
  return std::to_string(cv::countNonZero(cv::Mat(change > 127))) + " pixels more likely changed than not";
}

}  // namespace

MatchSpec stereo_spec(int d_min, int d_max) {
  MatchSpec spec{"stereo", stereo_candidates(d_min, d_max), {static_cast<std::size_t>(d_max - d_min + 1)},
                 "\"min_disparity\":" + std::to_string(d_min) + ",\"max_disparity\":" + std::to_string(d_max)};
  spec.d_min = d_min;
  spec.d_max = d_max;
  return spec;
}

MatchSpec flow_spec(int range, int stride) {
  MatchSpec spec{"flow", flow_candidates(range, stride), {}, ""};
  const int steps = 2 * (range / stride) + 1, first = -(range / stride) * stride;
  spec.volume_shape = {static_cast<std::size_t>(steps), static_cast<std::size_t>(steps)};
  spec.candidate_json = "\"flow_range\":" + std::to_string(range) + ",\"flow_stride\":" + std::to_string(stride) +
                        ",\"flow_first\":" + std::to_string(first);
  spec.flow_range = range;
  return spec;
}

MatchSpec change_spec() { return {"change", change_candidates(), {}, "\"candidates\":1"}; }

const char* dtype_name(io::NpyDtype dtype) { return dtype == io::NpyDtype::float16 ? "float16" : "float32"; }

std::vector<std::string> match_output_files(const std::string& mode, const OutputSettings& settings) {
  std::vector<std::string> files;
  if (settings.write_volume) files.push_back("cost.npy");
  files.push_back("cost.json");
  if (mode == "stereo") {
    files.insert(files.end(), {"disparity.pfm", "disparity.png", "valid.png", "preview.png"});
    if (settings.crf) files.insert(files.end(), {"disparity_crf.pfm", "confidence.png", "preview_crf.png"});
    if (settings.crf && settings.crf_left_right_check) files.push_back("disparity_crf_lrc.pfm");
  } else if (mode == "flow") {
    files.insert(files.end(), {"flow.flo", "preview.png"});
    if (settings.crf) files.insert(files.end(), {"flow_crf.flo", "preview_crf.png"});
  }
  else if (mode == "change") files.insert(files.end(), {"change.png", "preview.png"});
  else throw std::invalid_argument("unknown matching mode '" + mode + "' (stereo, flow, change)");
  return files;
}

std::string write_match_outputs(const std::string& out_dir, const MatchSpec& spec, const OutputSettings& settings,
                                const MatchProvenance& provenance, const cv::Mat& first, const cv::Mat& second,
                                std::span<const float> cost) {
  const int width = first.cols, height = first.rows;
  std::vector<std::size_t> shape{static_cast<std::size_t>(height), static_cast<std::size_t>(width)};
  shape.insert(shape.end(), spec.volume_shape.begin(), spec.volume_shape.end());
  if (settings.write_volume) io::write_npy((fs::path(out_dir) / "cost.npy").string(), settings.dtype, shape, cost);
  const std::string sidecar = sidecar_json(spec, settings, provenance, shape);
  io::write_file_atomically((fs::path(out_dir) / "cost.json").string(),
                            std::span(reinterpret_cast<const unsigned char*>(sidecar.data()), sidecar.size()));
  if (spec.mode == "stereo") return write_stereo(out_dir, spec, settings, provenance.device, first, second, cost);
  if (spec.mode == "flow") return write_flow(out_dir, spec, settings, provenance.device, first, cost);
  if (spec.mode == "change") return write_change(out_dir, width, height, cost);
  throw std::invalid_argument("unknown matching mode '" + spec.mode + "' (stereo, flow, change)");
}

}  // namespace matchboost
