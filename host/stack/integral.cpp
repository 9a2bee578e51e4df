#include "host/stack/integral.hpp"

#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>

namespace matchboost {

namespace {

struct ColumnsPush {
  std::int32_t image_width, image_height, grid_width, grid_height;
};
struct RowsPush {
  std::int32_t grid_width, grid_height;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of both integral shaders

std::uint32_t groups_for(int items, std::uint32_t group_size) {
  return (static_cast<std::uint32_t>(items) + group_size - 1) / group_size;
}

}  // namespace

IntegralImageKernel::IntegralImageKernel(const vk::Context& context, std::uint64_t binding_limit)
    : context_(context),
      binding_limit_(effective_binding_limit(context.info().largest_binding(), binding_limit)),
      rows_(context, {"integral_rows", 1, sizeof(RowsPush), {}}),
      stream_(context, 8) {}

const vk::ComputePipeline& IntegralImageKernel::columns_pipeline(int cell) {
  auto it = columns_.find(cell);
  if (it == columns_.end())
    it = columns_.emplace(cell, vk::ComputePipeline(context_, {"integral_columns", 2, sizeof(ColumnsPush),
                                                                {static_cast<std::uint32_t>(cell)}}))
             .first;
  return it->second;
}

void IntegralImageKernel::reserve(vk::Buffer& buffer, std::size_t bytes, vk::MemoryUse use) {
  if (buffer.size() < bytes) {
    buffer = vk::Buffer();  // release first so old and new never both occupy the heap
    buffer = vk::Buffer(context_, bytes, use);
  }
}

void IntegralImageKernel::check_limits(const IntegralShape& shape) const {
  // Loop iterations per invocation (see DeviceInfo::max_shader_loop_iterations): the
  // columns pass walks every cell row (cell rows x (cell + 1) steps each) plus the border
  // column; the rows pass walks one row.
  const vk::DeviceInfo& info = context_.info();
  const auto cell_steps = static_cast<std::uint64_t>(shape.cell) * static_cast<std::uint64_t>(shape.cell + 1) + 1;
  const std::uint64_t loop_iterations =
      std::max<std::uint64_t>(static_cast<std::uint64_t>(shape.grid_height()) * (cell_steps + 1) + 1,
                              static_cast<std::uint64_t>(shape.grid_width()) + 1);
  if (info.max_shader_loop_iterations != 0 && loop_iterations > info.max_shader_loop_iterations)
    throw std::runtime_error("integral image: a " + std::to_string(shape.image_width) + "x" +
                             std::to_string(shape.image_height) + " image needs ~" + std::to_string(loop_iterations) +
                             " loop iterations per invocation, above " + info.name + "'s limit of " +
                             std::to_string(info.max_shader_loop_iterations));
}

void IntegralImageKernel::record(vk::CommandStream& stream, const IntegralShape& shape, const vk::BufferRange& values,
                                 const vk::BufferRange& sums) {
  check_limits(shape);
  const auto channels = static_cast<std::uint32_t>(shape.channels);
  const ColumnsPush columns_push{shape.image_width, shape.image_height, shape.grid_width(), shape.grid_height()};
  const RowsPush rows_push{shape.grid_width(), shape.grid_height()};
  const std::array<vk::BufferRange, 2> columns_bindings{{values, sums}};
  const std::array<vk::BufferRange, 1> rows_bindings{{sums}};
  stream.dispatch(columns_pipeline(shape.cell), columns_bindings, &columns_push, sizeof columns_push,
                  {groups_for(shape.grid_width(), kGroupSize), channels, 1}, "integral_columns");
  stream.barrier();
  stream.dispatch(rows_, rows_bindings, &rows_push, sizeof rows_push,
                  {groups_for(shape.grid_height(), kGroupSize), channels, 1}, "integral_rows");
}

IntegralPlanes IntegralImageKernel::run(const ChannelPlanes& input, int cell, IntegralRunStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  IntegralPlanes out{integral_shape_for(input, cell), {}};
  const IntegralShape& shape = out.shape;
  check_limits(shape);
  out.sums.resize(shape.total_size());

  const std::size_t in_plane_bytes = input.plane_size() * sizeof(std::int32_t);
  const std::size_t out_plane_bytes = shape.plane_size() * sizeof(std::uint32_t);
  const ChannelChunks chunks = plan_channel_chunks(shape.channels, in_plane_bytes, out_plane_bytes, binding_limit_,
                                                   context_.info().max_workgroup_count[1], "integral image");
  reserve(values_, in_plane_bytes * static_cast<std::size_t>(chunks.channels_per_chunk), vk::MemoryUse::device);
  reserve(sums_, out_plane_bytes * static_cast<std::size_t>(chunks.channels_per_chunk), vk::MemoryUse::device);
  reserve(upload_, values_.size(), vk::MemoryUse::upload);
  reserve(download_, sums_.size(), vk::MemoryUse::download);

  IntegralRunStats local;
  local.chunks = chunks.count();
  for (int chunk = 0; chunk < chunks.count(); ++chunk) {
    const auto n = static_cast<std::size_t>(chunks.size(chunk));
    const auto first = static_cast<std::size_t>(chunks.first(chunk));
    const std::size_t in_bytes = n * in_plane_bytes, out_bytes = n * out_plane_bytes;
    std::memcpy(upload_.mapped(), input.values.data() + first * input.plane_size(), in_bytes);
    upload_.flush(0, in_bytes);
    IntegralShape chunk_shape = shape;
    chunk_shape.channels = static_cast<int>(n);

    stream_.begin();
    stream_.copy(upload_, 0, values_, 0, in_bytes, "upload");
    stream_.barrier();
    record(stream_, chunk_shape, {&values_, 0, in_bytes}, {&sums_, 0, out_bytes});
    stream_.barrier();
    stream_.copy(sums_, 0, download_, 0, out_bytes, "download");
    stream_.barrier();
    stream_.submit_and_wait();

    download_.invalidate(0, out_bytes);
    std::memcpy(out.sums.data() + first * shape.plane_size(), download_.mapped(), out_bytes);
    for (const vk::KernelTime& t : stream_.times())
      (t.label == "integral_columns" ? local.columns_ms : t.label == "integral_rows" ? local.rows_ms : local.transfer_ms) += t.ms;
  }
  local.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (stats) *stats = local;
  return out;
}

}  // namespace matchboost
