#include "host/stumps/cost_volume.hpp"

#include "host/stack/channel_chunks.hpp"
#include "host/stumps/device_bands.hpp"
#include "host/stumps/device_cells.hpp"
#include "host/stumps/stump_groups.hpp"
#include "host/stumps/stumps_device_stereo.hpp"
#include "host/stumps/stumps_fast.hpp"
#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace matchboost {

namespace {

struct Push {
  std::int32_t width, height, grid_width, grid_height, cell;
  std::uint32_t stump_count, candidate_count;
  std::int32_t row_begin;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of stumps.comp

void check_pair(const RepresentationStack& a, const RepresentationStack& b, std::span<const CandidateOffset> candidates) {
  if (a.width() != b.width() || a.height() != b.height())
    throw std::invalid_argument("cost volume: the two images differ in size (" + std::to_string(a.width()) + "x" +
                                std::to_string(a.height()) + " and " + std::to_string(b.width()) + "x" +
                                std::to_string(b.height()) + ")");
  if (a.path() != b.path()) throw std::invalid_argument("cost volume: the two stacks are on different paths");
  if (candidates.empty()) throw std::invalid_argument("cost volume: no candidates");
}

int cell_of(const RepresentationStack& s, int r) {
  return static_cast<Representation>(r) == Representation::texton_mean ? 1 : s.cell();
}

void run_reference(const RepresentationStack& image1, const RepresentationStack& image2,
                   const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates,
                   const BandConsumer& consume, int rows_per_band, CpuEvaluation evaluation, CostVolumeStats& stats) {
  const int width = image1.width(), height = image1.height();
  const int band = rows_per_band > 0 ? rows_per_band : 16;
  std::vector<std::int32_t> acc;
  for (int row = 0; row < height; row += band) {
    const int end = std::min(height, row + band);
    acc.assign(static_cast<std::size_t>(end - row) * static_cast<std::size_t>(width) * candidates.size(), 0);
    accumulate_cost_rows(image1, image2, stumps, candidates, row, end, acc, evaluation);
    consume(row, end, acc);
    ++stats.bands;
  }
}

void run_device(const vk::Context& context, const RepresentationStack& image1, const RepresentationStack& image2,
                const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates,
                const BandConsumer& consume, int rows_per_band, std::uint64_t binding_limit, CostVolumeStats& stats) {
  const vk::DeviceInfo& info = context.info();
  const std::uint64_t limit = effective_binding_limit(info.largest_binding(), binding_limit);
  const int width = image1.width(), height = image1.height();
  const auto candidate_count = static_cast<std::uint32_t>(candidates.size());
  const std::uint64_t items_per_row = static_cast<std::uint64_t>(width) * candidate_count;
  if ((items_per_row + kGroupSize - 1) / kGroupSize > info.max_workgroup_count[0])
    throw std::runtime_error("cost volume: " + std::to_string(items_per_row) +
                             " pixel-candidate pairs per row exceed the device's workgroup limit");
  const std::uint64_t row_bytes = items_per_row * sizeof(std::int32_t);
  if (row_bytes > limit) throw std::runtime_error("cost volume: one row of the volume exceeds the device's largest binding");
  int band = static_cast<int>(std::min<std::uint64_t>({limit / row_bytes, info.max_workgroup_count[1],
                                                       static_cast<std::uint64_t>(height)}));
  if (rows_per_band > 0) band = std::min(band, rows_per_band);
  // The shader walks one group's stumps in one loop; keep it within the driver's budget.
  const std::uint32_t budget = info.max_shader_loop_iterations;
  const StumpBlocks blocks = stump_blocks(info, budget == 0 ? std::size_t{1} << 20 : budget - 64);
  const StumpUpload packed = group_stumps(image1, image2, stumps, blocks.alignment, blocks.per_group);
  const std::vector<GpuStump>& uploaded = packed.stumps;
  const std::vector<StumpGroup>& groups = packed.groups;

  // The bags of words run on their cells, one invocation per cell and cell offset.
  const int grid_width = image1.shape(Representation::texton_words).grid_width();
  const int grid_height = image1.shape(Representation::texton_words).grid_height();
  const DeviceCells cells(context, candidates, image1.cell(), width, height, grid_width, band, limit);
  const std::uint64_t cell_items_per_row = static_cast<std::uint64_t>(grid_width) * static_cast<std::uint64_t>(cells.offset_count());
  if ((cell_items_per_row + kGroupSize - 1) / kGroupSize > info.max_workgroup_count[0])
    throw std::runtime_error("cost volume: " + std::to_string(cell_items_per_row) +
                             " cell-offset pairs per row exceed the device's workgroup limit");

  const vk::ComputePipeline pipeline(context, {"stumps", 5, sizeof(Push), {static_cast<std::uint32_t>(blocks.per_group)},
                                               {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_UINT),
                                                vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_UINT), vk::ReadOnlyBinding::uniform(2)}});
  vk::CommandStream stream(context, static_cast<std::uint32_t>(groups.size()) + 8);
  DeviceBands frame(context, uploaded, blocks.bytes(), static_cast<std::size_t>(band) * row_bytes);
  const vk::Buffer& acc = frame.accumulator();

  for (int row = 0; row < height; row += band) {
    const int end = std::min(height, row + band);
    const std::size_t bytes = static_cast<std::size_t>(end - row) * row_bytes;
    const DeviceCells::Band cell_band = cells.band(row, end);
    bool any_cells = false;
    frame.begin(stream, cells, row == 0, bytes, cell_band);
    for (const StumpGroup& g : groups) {
      stream.barrier();
      const IntegralShape& shape = image1.shape(static_cast<Representation>(g.representation));
      // A bag of words runs on its cells (a cell-1 problem on the grid), the rest on the pixels.
      const bool by_cells = cell_of(image1, g.representation) > 1;
      any_cells = any_cells || by_cells;
      const Push push = by_cells ? Push{grid_width, grid_height, shape.grid_width(), shape.grid_height(), 1,
                                        static_cast<std::uint32_t>(g.count), static_cast<std::uint32_t>(cells.offset_count()),
                                        cell_band.first_row}
                                 : Push{width, height, shape.grid_width(), shape.grid_height(), 1,
                                        static_cast<std::uint32_t>(g.count), candidate_count, row};
      const std::uint64_t items = by_cells ? cell_items_per_row : items_per_row;
      const std::array<vk::BufferRange, 5> bindings{
          {{g.chunk1.sums},
           {g.chunk2.sums},
           {&frame.stumps(), g.first * sizeof(GpuStump), blocks.bytes()},
           {by_cells ? &cells.offsets() : &cells.candidates()},
           by_cells ? vk::BufferRange{&cells.sums(), 0, cell_band.bytes} : vk::BufferRange{&acc, 0, bytes}}};
      stream.dispatch(pipeline, bindings, &push, sizeof push,
                      {static_cast<std::uint32_t>((items + kGroupSize - 1) / kGroupSize),
                       static_cast<std::uint32_t>(by_cells ? cell_band.rows : end - row), 1},
                      "stumps");
      ++stats.dispatches;
    }
    frame.finish(stream, cells, any_cells, row, end, bytes, {"stumps", "cell spread"}, stats, consume);
  }
}

}  // namespace

void check_stump_channels(const RepresentationStack& image, const StumpsByRepresentation& stumps) {
  for (int r = 0; r < kRepresentations; ++r)
    for (const StumpSpec& s : stumps[static_cast<std::size_t>(r)])
      image.require_channel(static_cast<Representation>(r), s.channel, "stumps");
}

void accumulate_cost_rows(const RepresentationStack& image1, const RepresentationStack& image2,
                          const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates, int row_begin,
                          int row_end, std::span<std::int32_t> acc, CpuEvaluation evaluation) {
  check_pair(image1, image2, candidates);
  check_stump_channels(image1, stumps);
  const int width = image1.width(), height = image1.height();
  for (int r = 0; r < kRepresentations; ++r) {
    const auto rep = static_cast<Representation>(r);
    if (stumps[static_cast<std::size_t>(r)].empty()) continue;
    const RepresentationPair pair{&image1.host_integral(rep), &image2.host_integral(rep), cell_of(image1, r)};
    if (evaluation == CpuEvaluation::fast)
      accumulate_stumps_fast(pair, width, height, stumps[static_cast<std::size_t>(r)], candidates, row_begin, row_end, acc);
    else
      accumulate_stumps_ref(pair, width, height, stumps[static_cast<std::size_t>(r)], candidates, row_begin, row_end, acc);
  }
}

void compute_cost_volume(const RepresentationStack& image1, const RepresentationStack& image2,
                         const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates,
                         const BandConsumer& consume, const vk::Context* context, int rows_per_band,
                         std::uint64_t binding_limit, CostVolumeStats* stats, CpuEvaluation cpu_evaluation) {
  check_pair(image1, image2, candidates);
  CostVolumeStats local;
  if (image1.path() != StackPath::device) {
    run_reference(image1, image2, stumps, candidates, consume, rows_per_band, cpu_evaluation, local);
  } else {
    if (!context) throw std::invalid_argument("cost volume: the device path needs a Vulkan context");
    int d_min = 0;
    if (is_stereo_range(candidates, d_min))
      run_device_stereo(*context, image1, image2, stumps, candidates, consume, rows_per_band, binding_limit, local);
    else
      run_device(*context, image1, image2, stumps, candidates, consume, rows_per_band, binding_limit, local);
  }
  if (stats) *stats = local;
}

}  // namespace matchboost
