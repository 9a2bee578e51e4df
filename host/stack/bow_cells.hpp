#pragma once
// Bag-of-words cell histograms on the Vulkan device (shaders/stack/bow_cells.comp), the same
// as kernels_ref/bow_cells.hpp.

#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"
#include "host/vk/context.hpp"

namespace matchboost {

struct BowCellsJob {
  const vk::Buffer* words = nullptr;    // [pixel][8] uint32, all pixels of the image
  const vk::Buffer* weights = nullptr;  // [pixel][8] uint32
  int width = 0, height = 0, cell = 1;
  std::uint32_t first_word = 0, word_count = 0;
  vk::BufferRange histograms;           // word_count cleared planes of the cell grid
};

class BowCellsKernel {
 public:
  BowCellsKernel(const vk::Context& context, std::uint64_t binding_limit);
  // Records the scatter, in as many dispatches as the word/weight bindings need.
  void record(vk::CommandStream& stream, const BowCellsJob& job) const;
  // Dispatches record() issues for an image of `pixels` pixels.
  std::uint32_t dispatches_for(std::size_t pixels) const;

 private:
  const vk::Context& context_;
  std::size_t pixels_per_dispatch_;
  vk::ComputePipeline pipeline_;
};

}  // namespace matchboost
