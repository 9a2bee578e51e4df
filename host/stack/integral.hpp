#pragma once
// Integral images on the Vulkan device (shaders/stack/integral_columns.comp, then
// shaders/stack/integral_rows.comp), bit-identical to kernels_ref/integral.hpp. Inputs of any
// channel count are streamed through the device in chunks of whole channels sized to
// the device's storage-binding limit.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/integral.hpp"

#include <cstdint>
#include <map>
#include <memory>

namespace matchboost {

struct IntegralRunStats {
  int chunks = 0;
  double wall_ms = 0.0;      // the whole run() on the host: staging copies, transfers, kernels
  double columns_ms = 0.0;   // GPU time (timestamp queries) of integral_columns, all chunks
  double rows_ms = 0.0;      // GPU time of integral_rows, all chunks
  double kernel_ms() const { return columns_ms + rows_ms; }
  double transfer_ms = 0.0;  // GPU time of the upload and download copies
};

class IntegralImageKernel {
 public:
  // binding_limit: 0 uses the device's largest_binding() (maxStorageBufferRange on
  // lavapipe); a smaller value makes smaller chunks (it can never raise the limit).
  explicit IntegralImageKernel(const vk::Context& context, std::uint64_t binding_limit = 0);

  IntegralPlanes run(const ChannelPlanes& input, int cell, IntegralRunStats* stats = nullptr);

  // Records both passes into `stream` for data already on the device: `values` holds
  // shape.channels planes of image_width x image_height int32 values, `sums` receives
  // the shape's integral planes. The caller orders what comes before and after with
  // barriers; bindings must fit the device limits (the caller splits by channel).
  void record(vk::CommandStream& stream, const IntegralShape& shape, const vk::BufferRange& values,
              const vk::BufferRange& sums);

  // Throws if the shape exceeds a device limit the shaders cannot split around.
  void check_limits(const IntegralShape& shape) const;

 private:
  const vk::ComputePipeline& columns_pipeline(int cell);
  void reserve(vk::Buffer& buffer, std::size_t bytes, vk::MemoryUse use);

  const vk::Context& context_;
  std::uint64_t binding_limit_;
  std::map<int, vk::ComputePipeline> columns_;  // one specialization per cell size
  vk::ComputePipeline rows_;
  vk::CommandStream stream_;
  vk::Buffer values_, sums_, upload_, download_;
};

}  // namespace matchboost
