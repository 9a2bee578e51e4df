#pragma once
// SGM's aggregation on a Vulkan device (shaders/sgm/sgm_paths.comp): the recurrence of
// kernels_ref/sgm.hpp along its 8 directions, bit for bit. The volumes stay on the
// device for the whole run; each direction is dispatched band by band of rows, each band
// binding at most the device's storage-binding limit (a KITTI pair at 128 disparities:
// 60 MB of costs, 119 MB of sums), the path lines carrying L_r from one band to the next.
#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/sgm.hpp"

#include <cstdint>
#include <map>
#include <span>
#include <vector>

namespace matchboost {

struct SgmRunStats {
  int bands = 0;
  double wall_ms = 0.0;      // the whole aggregate() on the host: staging copies, transfers, kernels
  double kernel_ms = 0.0;    // GPU time (timestamp queries) of the path passes
  double transfer_ms = 0.0;  // GPU time of the uploads, the zeroing and the download
};

class SgmDeviceKernel {
 public:
  // `binding_limit`: 0 uses the device's largest_binding(); smaller values make more
  // bands (tests). `lanes`: invocations per path line; 0 picks 16 on lavapipe (each
  // barrier is a context switch there) and 32 elsewhere (a warp on NVIDIA, libSGM's choice).
  explicit SgmDeviceKernel(const vk::Context& context, std::uint64_t binding_limit = 0, std::uint32_t lanes = 0);
  ~SgmDeviceKernel();

  // As sgm_aggregate: the same checks, the same sums. Throws std::runtime_error when a
  // row of sums exceeds the binding limit or a path line the device's loop budget.
  SgmSums aggregate(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width, int height,
                    int disparities, const SgmParams& params, SgmRunStats* stats = nullptr);

  std::uint32_t lanes() const { return lanes_; }

 private:
  const vk::ComputePipeline& pipeline(std::uint32_t per_lane);

  const vk::Context& context_;
  std::uint64_t binding_limit_;
  std::uint32_t lanes_;
  std::map<std::uint32_t, vk::ComputePipeline> pipelines_;  // one per disparities-per-lane
};

}  // namespace matchboost
