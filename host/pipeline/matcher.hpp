#pragma once
// One model, one evaluation path, any number of image pairs: the classifier's cost
// volume of a pair, shared by `matchboost stereo|flow|change`, `eval`, `batch` and
// training's validation. Loads nothing and writes nothing itself.
#include "host/model/model.hpp"
#include "host/pipeline/compute_path.hpp"
#include "host/stack/representation_stack.hpp"
#include "host/stumps/cost_volume.hpp"
#include "host/vk/context.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace matchboost {

struct MatcherOptions {
  ComputePath path = ComputePath::vulkan;
  std::string device;       // vulkan: as vk::ContextOptions::device ("" = default)
  bool validation = false;  // vulkan: enable the validation layer
};
// The options of a chosen path (on Vulkan, its first device).
MatcherOptions matcher_options(const PathChoice& choice, bool validation = false);

// Per-stage wall times of one pair, milliseconds.
struct MatchTimings {
  double features_ms = 0.0;
  double volume_ms = 0.0;
};

// Both images of a pair as the classifier reads them (Matcher::prepare): what a batch
// builds on CPU threads for the next pairs while the current one is evaluated.
struct PreparedPair {
  RepresentationStack first, second;
  double features_ms = 0.0;  // wall time of prepare()
  int width() const { return first.width(); }
  int height() const { return first.height(); }
};

// Called after each band of rows [row_begin, row_end) of the volume is final.
using BandProgress = std::function<void(int row_begin, int row_end)>;

// Candidate lists of the three problems.
std::vector<CandidateOffset> stereo_candidates(int d_min, int d_max);         // x2 = x1 - d
std::vector<CandidateOffset> flow_candidates(int range, int stride);          // x2 = x1 + (fx, fy), fx fastest
// The side of the square grid that flow_candidates lays out (evenly spaced vectors in
// rows, fx fastest and increasing, then fy), or 0 when the candidates are no such grid.
int flow_grid_side(std::span<const CandidateOffset> candidates);
inline std::vector<CandidateOffset> change_candidates() { return {{0, 0}}; }  // x2 = x1

// Throws std::invalid_argument when some candidate leaves a width x height image for
// every pixel (|dx| >= width or |dy| >= height): a range wider than the image, whose
// volume would hold a slice of nothing but NaN.
void check_candidates_fit(std::span<const CandidateOffset> candidates, int width, int height);

class Matcher {
 public:
  Matcher(model::Model model, const MatcherOptions& options);
  ~Matcher();
  Matcher(const Matcher&) = delete;
  Matcher& operator=(const Matcher&) = delete;

  const model::Model& model() const { return model_; }
  ComputePath path() const { return options_.path; }
  const vk::Context* context() const { return context_.get(); }  // null off the Vulkan path
  // The validation layer's messages since the last call (MatcherOptions::validation);
  // empty off the Vulkan path.
  std::vector<std::string> take_validation_messages() const;

  // The representation stacks of both images. Both CV_8UC3 of the same size
  // (std::invalid_argument otherwise). May run on another thread while cost_volume()
  // evaluates an earlier pair (on the Vulkan path both submit to the device's queue,
  // which vk::Context serialises).
  PreparedPair prepare(const cv::Mat& first, const cv::Mat& second) const;

  // cost[(y * width + x) * candidates.size() + c] = -H / kStumpOne (lower is a better
  // match), NaN where the candidate leaves the second image. The pair must come from
  // this matcher's prepare().
  std::vector<float> cost_volume(const PreparedPair& pair, std::span<const CandidateOffset> candidates,
                                 const BandProgress& progress = {}, MatchTimings* timings = nullptr) const;
  // prepare() then cost_volume().
  std::vector<float> cost_volume(const cv::Mat& first, const cv::Mat& second, std::span<const CandidateOffset> candidates,
                                 const BandProgress& progress = {}, MatchTimings* timings = nullptr) const;

 private:
  model::Model model_;
  MatcherOptions options_;
  StackConfig config_;
  std::unique_ptr<vk::Context> context_;
};

}  // namespace matchboost
