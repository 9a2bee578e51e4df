#include "host/stumps/stumps_device_stereo.hpp"

#include "host/stack/channel_chunks.hpp"
#include "host/stumps/device_bands.hpp"
#include "host/stumps/device_cells.hpp"
#include "host/stumps/stereo_border.hpp"
#include "host/stumps/stump_groups.hpp"
#include "host/stumps/stumps_fast_stereo.hpp"
#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"
#include "host/vk/compute_pipeline.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

constexpr std::uint32_t kPixels = 8, kCandidates = 16;  // specialization constants of stumps_stereo.comp
static_assert(kPixels % 4 == 0 && kCandidates % 4 == 0, "stumps_stereo.comp reads its tables as vec4s");
constexpr std::uint32_t kTablesGroup = 64;              // local_size_x of stump_tables.comp
constexpr std::uint32_t kStereoGroup = 8;               // local_size_x of stumps_stereo.comp
constexpr std::uint32_t kBorderGroup = 8;               // local_size_x of stumps_stereo_border.comp
constexpr int kMaxBandRows = 64;                        // keeps the tables buffer to tens of MiB

// Loop iterations of stumps_stereo.comp, counting every loop as if it were not unrolled:
// per stump the vec4 fetches, the PIXELS + PIXELS + CANDIDATES - 1 entries taken from
// them, then PIXELS x CANDIDATES tests in PIXELS outer iterations, plus the stump loop
// itself; once per invocation the zeroing and the write-back. (The border pass loops
// over a block once.)
constexpr std::uint32_t kWindow = kPixels + kCandidates - 1;  // table entries of image 2 per stump (WINDOW)
constexpr std::uint32_t kIterationsPerStump =
    1 + kPixels / 4 + (kWindow + 3) / 4 + kPixels + kWindow + kPixels + kPixels * kCandidates;
constexpr std::uint32_t kIterationsOnce = 2 * (kPixels + kPixels * kCandidates);

// All three passes run at cell 1, on a grid of width x height positions.
struct TablesPush {
  std::int32_t width, height, row_begin, rows, shift, row1_floats, row2_floats, invocations;
};
struct BorderPush {
  std::int32_t width, height;
  std::uint32_t stump_count;
  std::int32_t left, right, d_min, candidate_count, row_begin, rows;
};
struct StereoPush {
  std::int32_t width, height;
  std::uint32_t stump_count;
  std::int32_t d_min, candidate_count, row_begin, rows, sum_b, shift, row1_floats, row2_floats;
};

// The box-sum tables of one stump and row (stump_tables.comp): image 1's entries, x at
// x, then image 2's, x2 at x2 + shift, each padded to whole vec4s. The shift makes the
// window of x2 that an invocation of stumps_stereo.comp reads, which starts at
// x - d - (CANDIDATES - 1) for the first x and d of its tile, start a vec4: x is a
// multiple of 4 there and d = d_min + a multiple of CANDIDATES.
struct TableLayout {
  std::int32_t shift, row1_floats, row2_floats;

  static TableLayout for_disparities(int width, int d_min) {
    return TableLayout(width, ((d_min + static_cast<int>(kCandidates) - 1) % 4 + 4) % 4);
  }
  std::int32_t floats() const { return row1_floats + row2_floats; }
  // The most any layout of a grid this wide takes (shift 3).
  static std::uint64_t largest_floats(int width) { return static_cast<std::uint64_t>(TableLayout(width, 3).floats()); }

 private:
  TableLayout(int width, int image2_shift)
      : shift(image2_shift), row1_floats(round_up4(width)), row2_floats(round_up4(width + image2_shift)) {}
  static std::int32_t round_up4(int n) { return (n + 3) / 4 * 4; }
};

std::uint32_t groups_for(std::uint64_t items, std::uint32_t per_group, std::uint32_t limit, const char* what) {
  const std::uint64_t groups = (items + per_group - 1) / per_group;
  if (groups > limit)
    throw std::runtime_error("cost volume: " + std::to_string(items) + " " + what + " exceed the device's workgroup limit");
  return static_cast<std::uint32_t>(groups);
}

// Where the two stereo passes of one group run: the pixels (cell-1 representations)
// or, for a bag of words, its cells (kernels_ref/cell_candidates.hpp: the stumps once
// per cell and cell offset, at cell 1 on the grid, spread afterwards). Per band: its
// rows there and the accumulator they write.
struct StereoTarget {
  int width, d_min, candidates;
  TableLayout tables;
  std::uint32_t stereo_x, stereo_y, border_x;  // workgroups of the passes
  int row_begin = 0, rows = 0;
  const vk::Buffer* acc = nullptr;
  VkDeviceSize acc_bytes = 0;

  StereoTarget(const vk::DeviceInfo& info, int target_width, int target_d_min, int target_candidates)
      : width(target_width),
        d_min(target_d_min),
        candidates(target_candidates),
        tables(TableLayout::for_disparities(target_width, target_d_min)),
        stereo_x(groups_for((static_cast<std::uint64_t>(width) + kPixels - 1) / kPixels, kStereoGroup,
                            info.max_workgroup_count[0], "pixel tiles per row")),
        stereo_y(groups_for(static_cast<std::uint64_t>(candidates), kCandidates, info.max_workgroup_count[1],
                            "candidate tiles")),
        border_x(groups_for(static_cast<std::uint64_t>(candidates), kBorderGroup, info.max_workgroup_count[0],
                            "candidates")) {}
};

int cell_of(const RepresentationStack& s, int r) {
  return static_cast<Representation>(r) == Representation::texton_mean ? 1 : s.cell();
}

}  // namespace

void run_device_stereo(const vk::Context& context, const RepresentationStack& image1, const RepresentationStack& image2,
                       const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidate_list,
                       const BandConsumer& consume, int rows_per_band, std::uint64_t binding_limit, CostVolumeStats& stats,
                       std::size_t max_stumps_per_dispatch) {
  int d_min = 0;
  if (!is_stereo_range(candidate_list, d_min))
    throw std::invalid_argument("cost volume: the stereo path needs candidates x - d for consecutive d");
  const int candidates = static_cast<int>(candidate_list.size());
  const vk::DeviceInfo& info = context.info();
  const std::uint64_t limit = effective_binding_limit(info.largest_binding(), binding_limit);
  const int width = image1.width(), height = image1.height();
  const auto n = static_cast<std::uint32_t>(candidates);

  const std::uint32_t budget = info.max_shader_loop_iterations;
  std::size_t per_dispatch = 4096;
  if (budget != 0) {
    if (budget <= kIterationsOnce + kIterationsPerStump)
      throw std::runtime_error("cost volume: the device's loop budget cannot run one stump of stumps_stereo.comp");
    per_dispatch = (budget - kIterationsOnce) / kIterationsPerStump;
  }
  if (max_stumps_per_dispatch > 0) per_dispatch = std::min(per_dispatch, max_stumps_per_dispatch);
  const StumpBlocks blocks = stump_blocks(info, per_dispatch);  // all three passes read a uniform block
  const StumpUpload packed = group_stumps(image1, image2, stumps, blocks.alignment, blocks.per_group);
  std::size_t largest_group = 1;
  for (const StumpGroup& g : packed.groups) largest_group = std::max(largest_group, g.count);

  // Bands: the accumulator and the tables of the largest group must fit one binding.
  const std::uint64_t acc_row_bytes = static_cast<std::uint64_t>(width) * n * sizeof(std::int32_t);
  const std::uint64_t table_row_bytes = largest_group * TableLayout::largest_floats(width) * sizeof(float);
  const std::uint64_t column_row_bytes = largest_group * 2u * (static_cast<std::uint64_t>(width) + 1) * sizeof(std::uint32_t);
  if (acc_row_bytes > limit || table_row_bytes > limit || column_row_bytes > limit)
    throw std::runtime_error(
        "cost volume: one row of the volume, of the stump tables or of their column sums exceeds the device's largest binding");
  int band = static_cast<int>(std::min<std::uint64_t>({limit / acc_row_bytes, limit / table_row_bytes, limit / column_row_bytes,
                                                       info.max_workgroup_count[1], info.max_workgroup_count[2],
                                                       static_cast<std::uint64_t>(height), kMaxBandRows}));
  if (rows_per_band > 0) band = std::min(band, rows_per_band);
  if (largest_group > info.max_workgroup_count[2])
    throw std::runtime_error("cost volume: a block of stumps exceeds the device's workgroup limit");

  // The bags of words share one cell grid; their stumps run on its cells.
  const DeviceCells cells(context, candidate_list, image1.cell(), width, height,
                          image1.shape(Representation::texton_words).grid_width(), band, limit);
  StereoTarget on_pixels(info, width, d_min, candidates);
  StereoTarget on_cells(info, cells.grid_width(), -cells.cells().offsets.front().dx, cells.offset_count());

  // What each group needs in every band. The border pass reads the group twice more,
  // sorted by left and by right crop extent; those copies follow the packed stumps in
  // the same buffer, aligned.
  struct GroupPlan {
    bool by_cells = false;
    std::uint32_t sum_b = 0;  // of the group's b, wrapping like the accumulator
    BorderZone zone;
    std::array<std::size_t, 2> sorted_first{};  // by left, by right extent
  };
  std::vector<GpuStump> uploaded = packed.stumps;
  std::vector<GroupPlan> plans(packed.groups.size());
  for (std::size_t k = 0; k < packed.groups.size(); ++k) {
    const StumpGroup& g = packed.groups[k];
    const std::span<const GpuStump> group(packed.stumps.data() + g.first, g.count);
    GroupPlan& plan = plans[k];
    plan.by_cells = cell_of(image1, g.representation) > 1;
    const int grid_width = plan.by_cells ? on_cells.width : on_pixels.width;
    if (image1.shape(static_cast<Representation>(g.representation)).grid_width() != grid_width)
      throw std::logic_error("cost volume: the stereo passes need a representation at cell 1 on its grid");
    for (const GpuStump& s : group) plan.sum_b += static_cast<std::uint32_t>(s.b);
    plan.zone = border_zone(group, grid_width);
    for (std::size_t side = 0; side < 2; ++side) {
      uploaded.resize((uploaded.size() + blocks.alignment - 1) / blocks.alignment * blocks.alignment);
      plan.sorted_first[side] = uploaded.size();
      uploaded.insert(uploaded.end(), group.begin(), group.end());
      const std::span<GpuStump> copy = std::span<GpuStump>(uploaded).subspan(plan.sorted_first[side], g.count);
      for (std::size_t i = 0; i < copy.size(); ++i) copy[i].slot = static_cast<std::uint32_t>(i);  // column sums' row
      side == 0 ? sort_by_left_crop_extent(copy) : sort_by_right_crop_extent(copy);
    }
  }

  const auto block = static_cast<std::uint32_t>(blocks.per_group);
  const vk::ReadOnlyBinding integral1 = vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_UINT);
  const vk::ReadOnlyBinding integral2 = vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_UINT);
  const vk::ReadOnlyBinding stump_block = vk::ReadOnlyBinding::uniform(2);
  const vk::ComputePipeline tables_pipeline(context, {"stump_tables", 5, sizeof(TablesPush), {block}, {integral1, integral2, stump_block}});
  const vk::ComputePipeline stereo_pipeline(
      context, {"stumps_stereo", 3, sizeof(StereoPush), {kPixels, kCandidates, block},
                {vk::ReadOnlyBinding::uniform(0), vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32G32B32A32_SFLOAT)}});
  const vk::ComputePipeline border_pipeline(
      context, {"stumps_stereo_border", 4, sizeof(BorderPush), {block},
                {vk::ReadOnlyBinding::uniform(0), vk::ReadOnlyBinding::uniform(1), vk::ReadOnlyBinding::texels(2, VK_FORMAT_R32_UINT)}});
  vk::CommandStream stream(context, 3 * static_cast<std::uint32_t>(packed.groups.size()) + 8);
  const std::size_t block_bytes = blocks.bytes();
  DeviceBands frame(context, uploaded, block_bytes, static_cast<std::size_t>(band) * acc_row_bytes);
  const vk::Buffer& acc = frame.accumulator();
  const vk::Buffer& device_stumps = frame.stumps();
  vk::Buffer tables(context, static_cast<std::size_t>(band) * table_row_bytes, vk::MemoryUse::device);
  vk::Buffer columns(context, static_cast<std::size_t>(band) * column_row_bytes, vk::MemoryUse::device);

  for (int row = 0; row < height; row += band) {
    const int end = std::min(height, row + band), rows = end - row;
    const std::size_t bytes = static_cast<std::size_t>(rows) * acc_row_bytes;
    const DeviceCells::Band cell_band = cells.band(row, end);
    on_pixels.row_begin = row, on_pixels.rows = rows, on_pixels.acc = &acc, on_pixels.acc_bytes = bytes;
    on_cells.row_begin = cell_band.first_row, on_cells.rows = cell_band.rows, on_cells.acc = &cells.sums(),
    on_cells.acc_bytes = cell_band.bytes;
    bool any_cells = false;
    frame.begin(stream, cells, row == 0, bytes, cell_band);
    for (std::size_t k = 0; k < packed.groups.size(); ++k) {
      const StumpGroup& g = packed.groups[k];
      const GroupPlan& plan = plans[k];
      const int grid_height = image1.shape(static_cast<Representation>(g.representation)).grid_height();
      any_cells = any_cells || plan.by_cells;
      const StereoTarget& t = plan.by_cells ? on_cells : on_pixels;
      const vk::BufferRange group_stumps_range{&device_stumps, g.first * sizeof(GpuStump), block_bytes};
      const vk::BufferRange tables_range{
          &tables, 0, g.count * static_cast<std::size_t>(t.rows) * static_cast<std::size_t>(t.tables.floats()) * sizeof(float)};
      const vk::BufferRange columns_range{
          &columns, 0, g.count * static_cast<std::size_t>(t.rows) * 2u * (static_cast<std::size_t>(t.width) + 1) * sizeof(std::uint32_t)};
      // The tables pass writes every table entry and, from the corners it reads, the
      // column sums from max(0, x0) to the grid's width (so a column x + x0 for x up to
      // width - x0 <= width + left).
      const int tables_invocations = std::max(t.tables.row2_floats, t.width + 1 + plan.zone.left);
      stream.barrier();  // the previous group's second and third passes have read the tables
      const TablesPush tables_push{t.width,        grid_height,          t.row_begin,          t.rows,
                                   t.tables.shift, t.tables.row1_floats, t.tables.row2_floats, tables_invocations};
      const std::array<vk::BufferRange, 5> tables_bindings{
          {{g.chunk1.sums}, {g.chunk2.sums}, group_stumps_range, tables_range, columns_range}};
      stream.dispatch(tables_pipeline, tables_bindings, &tables_push, sizeof tables_push,
                      {groups_for(static_cast<std::uint64_t>(tables_invocations), kTablesGroup, info.max_workgroup_count[0],
                                  "table entries per row"),
                       static_cast<std::uint32_t>(t.rows), static_cast<std::uint32_t>(g.count)},
                      "stump tables");
      stream.barrier();
      const StereoPush stereo_push{t.width,        grid_height,          static_cast<std::uint32_t>(g.count),
                                   t.d_min,        t.candidates,         t.row_begin,
                                   t.rows,         static_cast<std::int32_t>(plan.sum_b),
                                   t.tables.shift, t.tables.row1_floats, t.tables.row2_floats};
      const std::array<vk::BufferRange, 3> stereo_bindings{{group_stumps_range, tables_range, {t.acc, 0, t.acc_bytes}}};
      stream.dispatch(stereo_pipeline, stereo_bindings, &stereo_push, sizeof stereo_push,
                      {t.stereo_x, t.stereo_y, static_cast<std::uint32_t>(t.rows)}, "stumps");
      stats.dispatches += 2;
      const BorderZone& zone = plan.zone;
      if (zone.left + zone.right == 0) continue;  // nothing cropped
      stream.barrier();  // the accumulator entries were written by the second pass
      const BorderPush border_push{t.width, grid_height, static_cast<std::uint32_t>(g.count), zone.left, zone.right,
                                   t.d_min, t.candidates, t.row_begin, t.rows};
      const std::array<vk::BufferRange, 4> border_bindings{
          {{&device_stumps, plan.sorted_first[0] * sizeof(GpuStump), block_bytes},
           {&device_stumps, plan.sorted_first[1] * sizeof(GpuStump), block_bytes},
           columns_range,
           {t.acc, 0, t.acc_bytes}}};
      stream.dispatch(border_pipeline, border_bindings, &border_push, sizeof border_push,
                      {t.border_x, static_cast<std::uint32_t>(zone.left + zone.right), static_cast<std::uint32_t>(t.rows)},
                      "stumps border");
      ++stats.dispatches;
    }
    frame.finish(stream, cells, any_cells, row, end, bytes, {"stump tables", "stumps", "stumps border", "cell spread"},
                 stats, consume);
  }
}

}  // namespace matchboost
