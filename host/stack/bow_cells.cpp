#include "host/stack/bow_cells.hpp"

#include "kernels_ref/soft_assign.hpp"

#include <algorithm>
#include <array>

namespace matchboost {

namespace {

struct Push {
  std::int32_t width, height, cell, grid_width, grid_height;
  std::uint32_t first_word, word_count, first_pixel, pixel_count;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of bow_cells.comp
constexpr std::size_t kPixelBytes = kNearestWords * sizeof(std::uint32_t);

}  // namespace

BowCellsKernel::BowCellsKernel(const vk::Context& context, std::uint64_t binding_limit)
    : context_(context), pipeline_(context, {"bow_cells", 3, sizeof(Push), {}}) {
  // Pixels per dispatch: bindings within the limit, workgroups within the x limit, and
  // a multiple of 256 pixels so every binding offset (a multiple of 8 KiB) meets any
  // device's minStorageBufferOffsetAlignment (at most 256 bytes by the Vulkan spec).
  const std::size_t by_binding = binding_limit / kPixelBytes;
  const std::size_t by_groups = std::size_t{context.info().max_workgroup_count[0]} * kGroupSize;
  pixels_per_dispatch_ = std::min(by_binding, by_groups) / 256 * 256;
  if (pixels_per_dispatch_ == 0) throw std::runtime_error("bag of words: the binding limit is too small");
}

std::uint32_t BowCellsKernel::dispatches_for(std::size_t pixels) const {
  return static_cast<std::uint32_t>((pixels + pixels_per_dispatch_ - 1) / pixels_per_dispatch_);
}

void BowCellsKernel::record(vk::CommandStream& stream, const BowCellsJob& job) const {
  const std::size_t pixels = static_cast<std::size_t>(job.width) * static_cast<std::size_t>(job.height);
  const int grid_width = (job.width + job.cell - 1) / job.cell, grid_height = (job.height + job.cell - 1) / job.cell;
  for (std::size_t first = 0; first < pixels; first += pixels_per_dispatch_) {
    if (first > 0) stream.barrier();  // the dispatches add into the same histograms
    const std::size_t n = std::min(pixels_per_dispatch_, pixels - first);
    const Push push{job.width, job.height, job.cell, grid_width, grid_height, job.first_word, job.word_count,
                    static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(n)};
    const std::array<vk::BufferRange, 3> bindings{{{job.words, first * kPixelBytes, n * kPixelBytes},
                                                   {job.weights, first * kPixelBytes, n * kPixelBytes},
                                                   job.histograms}};
    stream.dispatch(pipeline_, bindings, &push, sizeof push,
                    {static_cast<std::uint32_t>((n + kGroupSize - 1) / kGroupSize), 1, 1}, "bow_cells");
  }
}

}  // namespace matchboost
