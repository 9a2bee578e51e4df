#pragma once
// The permutohedral lattice filter on the Vulkan device (shaders/crf/lattice_splat.comp,
// lattice_blur.comp, lattice_slice.comp): the normalised filter of
// kernels_ref/permutohedral.hpp with the same arithmetic in the same order, so that on a
// device with IEEE float addition, multiplication and division (lavapipe) it gives the
// reference's bits; Vulkan allows division 2.5 ULP, so elsewhere the result may differ by
// up to 3 ULP. The lattice itself (keys, simplices, weights, blur neighbours and the
// splat lists sorted by lattice point) is built once on the host by PermutohedralLattice
// and uploaded; every filter then runs on the device.
//
// Work is split to the device's limits: per-point value buffers are bound in chunks of
// whole points (PointChunks), channels are filtered in blocks whose lattice fits one
// binding, and the splat of each block runs in passes, each gathering at most the loop
// budget's entries per lattice point from one chunk, in the reference's order.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/permutohedral.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace matchboost {

// Consecutive points in chunks of `per_chunk` (the last may be shorter), so that a
// per-point buffer of up to the planned bytes per point binds one chunk at a time at an
// aligned offset.
struct PointChunks {
  std::size_t points = 0, per_chunk = 0;
  std::size_t count() const { return per_chunk == 0 ? 0 : (points + per_chunk - 1) / per_chunk; }
  std::size_t first(std::size_t chunk) const { return chunk * per_chunk; }
  std::size_t size(std::size_t chunk) const { return std::min(per_chunk, points - first(chunk)); }
};

// The largest chunk, a multiple of 64 points and of the offset alignment in floats,
// whose `bytes_per_point` x points fit `binding_limit`. Throws std::runtime_error naming
// `what` when not even one such granule fits.
PointChunks plan_point_chunks(std::size_t points, std::size_t bytes_per_point, std::uint64_t binding_limit,
                              std::uint64_t offset_alignment, const std::string& what);

class DeviceLattice {
 public:
  // Uploads `lattice`'s structure. max_bytes_per_point: the widest per-point value
  // buffer the caller will bind (in or out), which sets the chunks. binding_limit: 0 =
  // the device's largest_binding(); loop_budget: 0 = the device's
  // max_shader_loop_iterations (or none); smaller values split the work further (tests).
  // Throws std::runtime_error when the structure cannot be bound within the limits.
  DeviceLattice(const vk::Context& context, const PermutohedralLattice& lattice, std::size_t max_bytes_per_point,
                std::uint64_t binding_limit = 0, std::uint32_t loop_budget = 0);

  const PointChunks& chunks() const { return chunks_; }
  int block_channels() const { return block_channels_; }  // channels per splat-blur-slice
  std::size_t splat_passes() const { return passes_.size(); }
  std::uint32_t dispatches_per_block() const;

  // One block of channels: in[point][in_stride] from in_offset (times the moment factor of
  // the point's pixel position, kernels_ref/mean_field.hpp: 0 = none, 1 x, 2 y, 3 x², 4 xy,
  // 5 y², about the centre of a width x height image) to out[point][out_stride] from
  // out_offset, normalised. `in` and `out` hold all points, bound chunk by chunk.
  struct Block {
    const vk::Buffer* in = nullptr;
    std::uint32_t in_stride = 0, in_offset = 0;
    const vk::Buffer* out = nullptr;
    std::uint32_t out_stride = 0, out_offset = 0;
    std::uint32_t channels = 0;  // at most block_channels()
    int moment = 0, width = 0, height = 0;
  };
  // Records splat, blur and slice of the block, with the barriers between them; the
  // caller orders what comes before and after with barriers.
  void record(vk::CommandStream& stream, const Block& block);

  // PermutohedralLattice::filter_normalised on the device: in and out points x channels.
  std::vector<float> filter_normalised(std::span<const float> in, int channels);

 private:
  struct Pass {
    std::size_t chunk;
    VkDeviceSize ranges_offset;  // of its ranges (lattice points x ivec2) in ranges_
  };
  void build_passes(const PermutohedralLattice& lattice);

  const vk::Context& context_;
  std::uint64_t binding_limit_;
  std::uint32_t loop_budget_;
  std::size_t points_, lattice_points_;
  std::uint32_t vertices_per_point_;
  PointChunks chunks_;
  int block_channels_ = 0;
  std::vector<Pass> passes_;
  VkDeviceSize ranges_bytes_per_pass_ = 0;
  vk::ComputePipeline splat_, blur_, slice_;
  vk::Buffer ranges_, entries_, weights_, vertices_, neighbours_, normaliser_;
  vk::Buffer lattice_a_, lattice_b_;  // blur ping-pong, lattice points x block channels
};

}  // namespace matchboost
