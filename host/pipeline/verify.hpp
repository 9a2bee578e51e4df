#pragma once
// Every stage of the pipeline run on the CPU reference and on a Vulkan device on the same
// input, each judged against the reference: what `matchboost verify` prints, and how a
// user checks a new GPU or driver.
#include "host/model/model.hpp"
#include "host/stack/representation_stack.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/stumps.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace matchboost {

// What every stage reads: the pair, the model, and both paths' stacks of both images
// (with the intermediates the comparisons need).
struct VerifyInput {
  cv::Mat first, second;
  model::Model model;
  StackConfig config;
  std::vector<CandidateOffset> candidates;
  const vk::Context* context = nullptr;
  std::array<StackIntermediates, 2> cpu_mid, device_mid;
  std::vector<RepresentationStack> cpu, device;  // [0] first image, [1] second
};

// Both images' stacks on the reference and on `context` for a valid `model`, and the
// stereo candidates 0 .. disparities - 1 (at most the image's width). The input must not
// outlive the context (its device stacks live there).
VerifyInput prepare_verify_input(cv::Mat first, cv::Mat second, model::Model model, int disparities,
                                 const vk::Context& context);

// One judged stage: what was compared, the measured difference, the tolerance.
struct StageVerdict {
  std::string stage;  // "integral images", "cost volume (vulkan)", ...
  std::string key;    // "integral", "assign", "stack", "costvolume", "fastcpu", "census", "sgm", "sgmfastcpu", "crf"
  std::string measured, tolerance;
  bool pass = false;
};

// The stages' keys, in pipeline order.
std::vector<std::string> verify_stage_keys();

// Every stage, in pipeline order. `perturbed`: keys of stages whose device (or fast-CPU)
// result is altered before it is compared, so that a test can show each check fails
// when its stage is wrong. `on_verdict`, if set, sees each verdict as soon as it is in.
std::vector<StageVerdict> verify_stages(const VerifyInput& input, const std::set<std::string>& perturbed = {},
                                        const std::function<void(const StageVerdict&)>& on_verdict = {});

}  // namespace matchboost
