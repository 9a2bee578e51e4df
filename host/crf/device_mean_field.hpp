#pragma once
// Mean field of the stereo CRF (kernels_ref/mean_field.hpp) on the Vulkan device: the
// marginals stay on the device across iterations; each iteration filters them (and,
// with planarity, their five position moments) on the lattice (host/crf/device_lattice.hpp),
// turns the filtered values into messages (shaders/crf/crf_messages.comp; on a label grid
// shaders/crf/crf_grid_messages.comp) and updates the
// marginals (shaders/crf/crf_update.comp).
//
// What stays on the CPU: the lattice's construction (once, PermutohedralLattice) and,
// with planarity, the RANSAC plane fit of every iteration (kernels_ref/local_planes.hpp):
// the update writes each pixel's argmax label, the host downloads those (4 bytes a
// pixel), fits the planes and uploads the slopes (8 bytes a pixel) before the next
// iteration's messages. Stats says what that round trip costs.
//
// Results: the filter is the reference's arithmetic (bit-identical on lavapipe); the
// planar messages are evaluated in float where the reference uses double, and the
// softmax in float as the reference's but with the device's exp and summation order, so
// the marginals agree within float rounding carried through the iterations, and the
// argmax agrees except at near-ties (tests/device_crf_test.cpp states the tolerance).
// The same device run twice gives the same bits.

#include "host/crf/device_lattice.hpp"
#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/mean_field.hpp"

#include <memory>
#include <span>
#include <vector>

namespace matchboost {

class DeviceMeanField {
 public:
  // Builds the lattice of the image's CRF features and uploads it. binding_limit and
  // loop_budget as for DeviceLattice (0: the device's). Throws std::invalid_argument for
  // bad parameters, std::runtime_error when the problem exceeds a device limit that the
  // work cannot be split around (e.g. more labels than the update's loop budget).
  DeviceMeanField(const vk::Context& context, const CrfImage& image, int labels, const CrfParams& params,
                  std::uint64_t binding_limit = 0, std::uint32_t loop_budget = 0);
  ~DeviceMeanField();

  // As mean_field() (kernels_ref/mean_field.hpp), for a unary of pixels x labels; the
  // planes (with planarity) by `planes`, empty: ransac_plane_fit, on the CPU.
  MeanFieldResult run(std::span<const float> unary, const PlaneFit& planes = {});

  // Per iteration of the last run: the CPU plane fit, and the round trip around it
  // (argmax labels down, slopes up: staging copies on the host plus the transfers' GPU
  // time), and the GPU time of the kernels; all 0 where not measured.
  struct Stats {
    std::vector<double> planes_ms, round_trip_ms, kernels_ms;
  };
  const Stats& stats() const { return stats_; }
  const DeviceLattice& lattice() const { return *lattice_; }

 private:
  struct Decision {
    float change;
    std::int32_t label;
  };
  void record_update(bool use_messages);
  void record_messages();
  void record_grid_messages();  // record_messages on a label grid: two separable passes
  vk::Buffer& messages();       // where record_messages leaves the messages
  double submit();  // returns the kernels' GPU time

  const vk::Context& context_;
  int width_, height_, labels_;
  std::vector<float> colour_;
  CrfParams params_;
  std::unique_ptr<DeviceLattice> lattice_;
  PointChunks chunks_;
  std::uint32_t moments_;
  int target_range_;  // target labels per message invocation
  vk::ComputePipeline messages_pipeline_, grid_messages_pipeline_, update_pipeline_;
  std::unique_ptr<vk::CommandStream> stream_;
  vk::Buffer unary_, q_, filtered_, messages_, slopes_, decisions_;
  vk::Buffer slopes_upload_, decisions_download_;
  Stats stats_;
};

}  // namespace matchboost
