#pragma once
// The census transform and its Hamming cost on a Vulkan device
// (shaders/sgm/census_transform.comp, shaders/sgm/census_cost.comp), bit for bit
// kernels_ref/census.hpp. The volume is written band by band of rows, each band within
// the device's storage-binding limit.
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/census.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace matchboost {

class CensusDeviceKernel {
 public:
  // `binding_limit`: 0 uses the device's largest_binding(); smaller values make more bands.
  explicit CensusDeviceKernel(const vk::Context& context, std::uint64_t binding_limit = 0);
  ~CensusDeviceKernel();

  // census_cost_volume(census_transform(left), census_transform(right), ...) with the
  // reference's checks: cost[(y * width + x) * disparities + k] for d = d_min + k.
  std::vector<std::uint8_t> cost_volume(std::span<const std::uint8_t> grey_left, std::span<const std::uint8_t> grey_right,
                                        int width, int height, const CensusWindow& window, int d_min, int disparities,
                                        int* bands_used = nullptr);

 private:
  const vk::Context& context_;
  std::uint64_t binding_limit_;
  vk::ComputePipeline transform_, cost_;
};

}  // namespace matchboost
