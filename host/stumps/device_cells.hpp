#pragma once
// The device side of kernels_ref/cell_candidates.hpp, shared by both device cost-volume
// paths: per band of pixel rows, the bag-of-words stumps are evaluated on the cells the
// band touches, for every cell offset, into sums(); spread() then adds those sums to
// the band's pixel accumulator with shaders/stumps/cell_spread.comp.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "kernels_ref/cell_candidates.hpp"

#include <span>
#include <vector>

namespace matchboost {

class DeviceCells {
 public:
  // Pixel candidates of a width x height image whose bags of words live on cells of
  // `cell` pixels (grid_width cells per row); bands of at most max_band_rows rows. Throws
  // if a band's cell sums exceed `binding_limit` bytes.
  DeviceCells(const vk::Context& context, std::span<const CandidateOffset> candidates, int cell, int width, int height,
              int grid_width, int max_band_rows, std::uint64_t binding_limit);

  const CellCandidates& cells() const { return cells_; }
  int offset_count() const { return static_cast<int>(cells_.offsets.size()); }
  int grid_width() const { return grid_width_; }
  // On the device (after upload()), as stumps.comp reads candidates: the pixel
  // candidates, and cells().offsets.
  const vk::Buffer& candidates() const { return candidate_list_; }
  const vk::Buffer& offsets() const { return offsets_; }

  // The cells of pixel rows [row_begin, row_end): cell rows [first_row, first_row + rows).
  struct Band {
    int first_row = 0, rows = 0;
    VkDeviceSize bytes = 0;  // of their sums
  };
  Band band(int row_begin, int row_end) const;
  const vk::Buffer& sums() const { return sums_; }

  // Records the copies of the constant inputs (once, before the first band).
  void upload(vk::CommandStream& stream) const;
  // Records the spread of a band's sums (written before; a barrier is recorded first)
  // into acc, the band's pixel accumulator of acc_bytes.
  void spread(vk::CommandStream& stream, int row_begin, int row_end, const vk::Buffer& acc, VkDeviceSize acc_bytes) const;

 private:
  const vk::Context* context_;
  CellCandidates cells_;
  std::vector<CandidateOffset> candidates_;
  int width_, height_, grid_width_;
  vk::ComputePipeline pipeline_;
  vk::Buffer staging_, index_, candidate_list_, offsets_, sums_;
};

}  // namespace matchboost
