#include "host/pipeline/pair_outputs.hpp"

#include "host/io/atomic_file.hpp"
#include "host/io/flo.hpp"
#include "host/io/json_writer.hpp"
#include "host/io/kitti_png.hpp"
#include "host/io/pfm.hpp"
#include "host/io/image_file.hpp"
#include "host/io/preview.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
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

std::string sidecar_json(const MatchSpec& spec, const OutputFiles& settings, const MatchProvenance& provenance,
                         const std::vector<std::size_t>& shape) {
  return "{\"mode\":" + JsonObject::quote(datasets::task_name(spec.task)) + ",\"left\":" + JsonObject::quote(provenance.left_path) +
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

void write_stereo(const std::string& out, const MatchResult& r) {
  const float d_min = static_cast<float>(r.spec.d_min), d_max = static_cast<float>(r.spec.d_max);
  io::write_pfm(out + "/disparity.pfm", r.disparity);
  cv::Mat kitti = r.disparity.clone();
  kitti.setTo(std::numeric_limits<float>::quiet_NaN(), r.valid == 0);  // KITTI: 0 = invalid
  io::write_kitti_disparity(out + "/disparity.png", kitti);
  io::write_png(out + "/valid.png", r.valid);
  io::write_png(out + "/preview.png", io::colourise_disparity(r.disparity, d_min, d_max));
  if (!r.sgm_disparity.empty()) {
    io::write_pfm(out + "/disparity_sgm.pfm", r.sgm_disparity);
    io::write_png(out + "/preview_sgm.png", io::colourise_disparity(r.sgm_disparity, d_min, std::max(d_max, d_min + 1)));
  }
  if (!r.crf) return;
  io::write_pfm(out + "/disparity_crf.pfm", r.crf->disparity);
  cv::Mat confidence;
  r.crf->confidence.convertTo(confidence, CV_8UC1, 255.0);
  io::write_png(out + "/confidence.png", confidence);
  // A single-disparity range still gets a valid colour scale.
  io::write_png(out + "/preview_crf.png", io::colourise_disparity(r.crf->disparity, d_min, std::max(d_max, d_min + 1)));
  if (!r.crf->left_right_checked.empty()) io::write_pfm(out + "/disparity_crf_lrc.pfm", r.crf->left_right_checked);
}

// The largest finite vector length of a CV_32FC2 flow, at least 1 px.
float largest_motion(const cv::Mat& flow) {
  float largest = 1.0f;
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x)
      if (const float m = std::hypot(f[x][0], f[x][1]); std::isfinite(m) && m < 1e9f) largest = std::max(largest, m);
  }
  return largest;
}

// With the refinement, the learned flow at the matching scale is the "_coarse" one.
std::string coarse_suffix(bool refined) { return refined ? "_coarse" : ""; }

void write_flow(const std::string& out, const MatchResult& r) {
  const auto scale = static_cast<float>(std::max(r.spec.flow_range, 1));
  const bool refined = !r.refined_flow.empty();
  const std::string coarse = coarse_suffix(refined);
  io::write_flo(out + "/flow" + coarse + ".flo", r.flow);
  io::write_png(out + "/valid" + coarse + ".png", r.valid);
  io::write_png(out + "/preview" + coarse + ".png", io::colourise_flow(r.flow, scale));
  if (r.crf) {
    io::write_flo(out + "/flow_crf" + coarse + ".flo", r.crf->flow);
    io::write_png(out + "/preview_crf" + coarse + ".png", io::colourise_flow(r.crf->flow, scale));
  }
  if (!refined) return;
  const bool fused = !r.fused_flow.empty();
  const cv::Mat& flow = fused ? r.fused_flow : r.refined_flow;
  // The full-size previews saturate at the flow's own largest motion, as Middlebury's
  // colour code does (the candidate range, the coarse previews' scale, washes out the
  // small motions most pairs have).
  const float full_scale = largest_motion(flow);
  io::write_flo(out + "/flow.flo", flow);
  io::write_kitti_flow(out + "/flow.png", flow);
  io::write_png(out + "/preview.png", io::colourise_flow(flow, full_scale));
  if (!fused) return;
  io::write_flo(out + "/flow_learned.flo", r.refined_flow);
  io::write_png(out + "/preview_learned.png", io::colourise_flow(r.refined_flow, full_scale));
  io::write_png(out + "/fusion_choice.png", cv::Mat(r.fusion_choice * 255));
}

void write_change(const std::string& out, const MatchResult& r) {
  cv::Mat change;
  r.change.convertTo(change, CV_8UC1, 255.0);
  io::write_png(out + "/change.png", change);
  // The operating point eval scores: more likely changed than not.
  io::write_png(out + "/change_mask.png", cv::Mat(r.change > 0.5f));
  io::write_png(out + "/preview.png", r.change_overlay);
  if (!r.crf) return;
  r.crf->change.convertTo(change, CV_8UC1, 255.0);
  io::write_png(out + "/change_crf.png", change);
  io::write_png(out + "/change_crf_mask.png", cv::Mat(r.crf->change > 0.5f));
}

}  // namespace

const char* dtype_name(io::NpyDtype dtype) { return dtype == io::NpyDtype::float16 ? "float16" : "float32"; }

std::vector<std::string> pair_output_files(Task task, const OutputFiles& settings,
                                           const Regularisation& regularisation) {
  std::vector<std::string> files;
  if (settings.write_volume) files.push_back("cost.npy");
  files.push_back("cost.json");
  const bool crf = regularisation.crf.has_value();
  switch (task) {
    case Task::stereo:
      files.insert(files.end(), {"disparity.pfm", "disparity.png", "valid.png", "preview.png"});
      if (regularisation.sgm) files.insert(files.end(), {"disparity_sgm.pfm", "preview_sgm.png"});
      if (crf) files.insert(files.end(), {"disparity_crf.pfm", "confidence.png", "preview_crf.png"});
      if (crf && regularisation.left_right_check) files.push_back("disparity_crf_lrc.pfm");
      break;
    case Task::flow: {
      const std::string coarse = coarse_suffix(regularisation.refine.has_value());
      files.insert(files.end(), {"flow" + coarse + ".flo", "valid" + coarse + ".png", "preview" + coarse + ".png"});
      if (crf) files.insert(files.end(), {"flow_crf" + coarse + ".flo", "preview_crf" + coarse + ".png"});
      if (regularisation.refine) files.insert(files.end(), {"flow.flo", "flow.png", "preview.png"});
      if (regularisation.dis_fusion) files.insert(files.end(), {"flow_learned.flo", "preview_learned.png", "fusion_choice.png"});
      break;
    }
    case Task::change:
      files.insert(files.end(), {"change.png", "change_mask.png", "preview.png"});
      if (crf) files.insert(files.end(), {"change_crf.png", "change_crf_mask.png"});
      break;
  }
  return files;
}

void write_pair_outputs(const std::string& out_dir, const MatchResult& result, const OutputFiles& settings,
                        const MatchProvenance& provenance) {
  std::vector<std::size_t> shape{static_cast<std::size_t>(result.height), static_cast<std::size_t>(result.width)};
  shape.insert(shape.end(), result.spec.volume_shape.begin(), result.spec.volume_shape.end());
  if (settings.write_volume) io::write_npy((fs::path(out_dir) / "cost.npy").string(), settings.dtype, shape, result.cost);
  const std::string sidecar = sidecar_json(result.spec, settings, provenance, shape);
  io::write_file_atomically((fs::path(out_dir) / "cost.json").string(),
                            std::span(reinterpret_cast<const unsigned char*>(sidecar.data()), sidecar.size()));
  switch (result.spec.task) {
    case Task::stereo: write_stereo(out_dir, result); break;
    case Task::flow: write_flow(out_dir, result); break;
    case Task::change: write_change(out_dir, result); break;
  }
}

}  // namespace matchboost
