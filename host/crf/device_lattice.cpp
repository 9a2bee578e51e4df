#include "host/crf/device_lattice.hpp"

#include "host/crf/device_transfer.hpp"
#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <numeric>

#include "host/vk/shader_division.hpp"
#include <stdexcept>

namespace matchboost {

namespace {

// Each kernel numbers its invocations (point, channel), channel-fastest, and divides by
// the block's channel count with vk::ShaderDivision (count_magic, count_shift).
struct SplatPush {
  std::uint32_t lattice_points, count, stride, channel_offset;
  std::int32_t first_point, moment, width, height;
  std::uint32_t accumulate, count_magic, count_shift, width_magic, width_shift;  // width: for the moments
};
struct BlurPush {
  std::uint32_t lattice_points, count, directions, direction, count_magic, count_shift;
};
struct SlicePush {
  std::uint32_t first_point, points, count, out_stride, out_offset, vertices_per_point, count_magic, count_shift;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of the three lattice shaders
// Channels per block at most: as the reference's channel block (it does not change any
// result, each channel is filtered independently).
constexpr int kMaxBlockChannels = 64;

// Workgroups for `items` invocations numbered row by row over a 2-D grid (the shaders'
// linear index), x within the device's limit.
std::array<std::uint32_t, 3> grid_for(const vk::Context& context, std::size_t items) {
  const std::uint64_t groups = (items + kGroupSize - 1) / kGroupSize;
  const std::uint64_t x = std::min<std::uint64_t>(std::max<std::uint64_t>(groups, 1), context.info().max_workgroup_count[0]);
  return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>((groups + x - 1) / x), 1};
}

constexpr double kMiB = 1024.0 * 1024.0;

void check_binds(std::size_t bytes, std::uint64_t limit, const std::string& what) {
  if (bytes > limit)
    throw std::runtime_error("device lattice: " + what + " takes " + std::to_string(static_cast<double>(bytes) / kMiB) +
                             " MiB, more than one storage binding of the device (" +
                             std::to_string(static_cast<double>(limit) / kMiB) + " MiB); use the CPU reference");
}

}  // namespace

PointChunks plan_point_chunks(std::size_t points, std::size_t bytes_per_point, std::uint64_t binding_limit,
                              std::uint64_t offset_alignment, const std::string& what) {
  // Chunk starts at multiples of `granule` points put every per-point buffer's chunk at
  // a multiple of granule x 4 bytes, a multiple of the alignment whatever the stride.
  const std::uint64_t granule = std::max<std::uint64_t>(kGroupSize, (offset_alignment + 3) / 4);
  const std::uint64_t fit = bytes_per_point == 0 ? points : binding_limit / bytes_per_point;
  const std::uint64_t per_chunk = fit >= points ? points : fit / granule * granule;
  if (points > 0 && per_chunk == 0)
    throw std::runtime_error(what + ": " + std::to_string(granule) + " points of " + std::to_string(bytes_per_point) +
                             " bytes exceed one storage binding (" + std::to_string(binding_limit) + " bytes)");
  return {points, static_cast<std::size_t>(per_chunk)};
}

DeviceLattice::DeviceLattice(const vk::Context& context, const PermutohedralLattice& lattice,
                             std::size_t max_bytes_per_point, std::uint64_t binding_limit, std::uint32_t loop_budget)
    : context_(context),
      binding_limit_(effective_binding_limit(context.info().largest_binding(), binding_limit)),
      loop_budget_(loop_budget != 0 ? loop_budget
                   : context.info().max_shader_loop_iterations != 0 ? context.info().max_shader_loop_iterations
                                                                    : std::numeric_limits<std::uint32_t>::max()),
      points_(lattice.points()),
      lattice_points_(lattice.lattice_points()),
      vertices_per_point_(static_cast<std::uint32_t>(lattice.dims() + 1)),
      chunks_(plan_point_chunks(points_, max_bytes_per_point, binding_limit_,
                                context.info().binding_offset_alignment(), "device lattice")),
      splat_(context, {"lattice_splat", 5, sizeof(SplatPush), {static_cast<std::uint32_t>(lattice.dims() + 1)},
                       {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32G32_SINT), vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_SINT),
                        vk::ReadOnlyBinding::texels(2, VK_FORMAT_R32_SFLOAT), vk::ReadOnlyBinding::texels(3, VK_FORMAT_R32_SFLOAT)}}),
      blur_(context, {"lattice_blur", 3, sizeof(BlurPush), {},
                      {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32G32_SINT), vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_SFLOAT)}}),
      slice_(context, {"lattice_slice", 5, sizeof(SlicePush), {},
                       {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_SINT), vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_SFLOAT),
                        vk::ReadOnlyBinding::texels(2, VK_FORMAT_R32_SFLOAT), vk::ReadOnlyBinding::texels(3, VK_FORMAT_R32_SFLOAT)}}) {
  if (loop_budget_ <= vertices_per_point_)
    throw std::runtime_error("device lattice: a loop budget of " + std::to_string(loop_budget_) +
                             " iterations cannot slice d + 1 = " + std::to_string(vertices_per_point_) + " vertices");
  check_binds(lattice.splat_entries().size_bytes(), binding_limit_, "the splat list");
  check_binds(lattice.vertices().size_bytes(), binding_limit_, "the simplex vertices");
  check_binds(lattice.neighbours().size_bytes(), binding_limit_, "the blur neighbours");
  block_channels_ = static_cast<int>(std::min<std::uint64_t>(
      {static_cast<std::uint64_t>(kMaxBlockChannels), binding_limit_ / (std::max<std::size_t>(lattice_points_, 1) * sizeof(float)),
       // Invocation numbers (point, channel) stay below 2^31, where vk::ShaderDivision is exact.
       static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max() / std::max<std::size_t>({lattice_points_, points_, 1}))}));
  if (block_channels_ < 1) check_binds(lattice_points_ * sizeof(float), binding_limit_, "one channel of the lattice");

  vk::CommandStream stream(context, 1);
  entries_ = upload_to_device(context, stream, lattice.splat_entries());
  weights_ = upload_to_device(context, stream, lattice.weights());
  vertices_ = upload_to_device(context, stream, lattice.vertices());
  neighbours_ = upload_to_device(context, stream, lattice.neighbours());
  normaliser_ = upload_to_device(context, stream, lattice.normaliser());
  build_passes(lattice);
  const std::size_t lattice_bytes = std::max<std::size_t>(lattice_points_ * static_cast<std::size_t>(block_channels_), 1) * sizeof(float);
  lattice_a_ = vk::Buffer(context, lattice_bytes, vk::MemoryUse::device);
  lattice_b_ = vk::Buffer(context, lattice_bytes, vk::MemoryUse::device);
}

void DeviceLattice::build_passes(const PermutohedralLattice& lattice) {
  // For each chunk of points, each lattice point's entries from that chunk are a
  // contiguous run of its (point-ordered) splat list; runs longer than the loop budget
  // are cut into rounds. Pass (chunk, round) gathers round `round` of every run.
  const std::span<const std::int32_t> begin = lattice.splat_begin(), entries = lattice.splat_entries();
  const auto d1 = static_cast<std::int32_t>(vertices_per_point_);
  const std::size_t alignment = std::max<std::size_t>(context_.info().binding_offset_alignment(), 8);
  ranges_bytes_per_pass_ = (std::max<std::size_t>(lattice_points_, 1) * 8 + alignment - 1) / alignment * alignment;
  check_binds(ranges_bytes_per_pass_, binding_limit_, "the splat ranges of one pass");
  const std::int64_t budget = loop_budget_ - 1;  // the loop's exit test counts as one more
  std::vector<std::int32_t> ranges;
  std::vector<std::int32_t> cursor(begin.begin(), begin.end() - 1);  // next entry of each lattice point
  for (std::size_t chunk = 0; chunk < chunks_.count(); ++chunk) {
    const auto end_point = static_cast<std::int32_t>(chunks_.first(chunk) + chunks_.size(chunk));
    std::vector<std::int32_t> run_end(lattice_points_);
    std::int64_t longest = 0;
    for (std::size_t m = 0; m < lattice_points_; ++m) {
      std::int32_t e = cursor[m];
      while (e < begin[m + 1] && entries[static_cast<std::size_t>(e)] / d1 < end_point) ++e;
      run_end[m] = e;
      longest = std::max<std::int64_t>(longest, e - cursor[m]);
    }
    for (std::int64_t done = 0; done < longest; done += budget) {
      passes_.push_back({chunk, static_cast<VkDeviceSize>(passes_.size()) * ranges_bytes_per_pass_});
      ranges.resize(passes_.size() * ranges_bytes_per_pass_ / sizeof(std::int32_t), 0);
      std::int32_t* out = ranges.data() + passes_.back().ranges_offset / sizeof(std::int32_t);
      for (std::size_t m = 0; m < lattice_points_; ++m) {
        const std::int32_t to = static_cast<std::int32_t>(std::min<std::int64_t>(run_end[m], cursor[m] + budget));
        out[2 * m] = cursor[m];
        out[2 * m + 1] = to;
        cursor[m] = to;
      }
    }
  }
  vk::CommandStream stream(context_, 1);
  ranges_ = upload_to_device(context_, stream, std::span<const std::int32_t>(ranges));
}

std::uint32_t DeviceLattice::dispatches_per_block() const {
  return static_cast<std::uint32_t>(passes_.size() + vertices_per_point_ + chunks_.count());
}

void DeviceLattice::record(vk::CommandStream& stream, const Block& block) {
  if (block.channels < 1 || block.channels > static_cast<std::uint32_t>(block_channels_))
    throw std::invalid_argument("device lattice: a block of " + std::to_string(block.channels) + " channels (1.." +
                                std::to_string(block_channels_) + " allowed)");
  if (block.in_offset + block.channels > block.in_stride || block.out_offset + block.channels > block.out_stride ||
      block.in_stride * sizeof(float) > block.in->size() / std::max<std::size_t>(points_, 1) ||
      block.out_stride * sizeof(float) > block.out->size() / std::max<std::size_t>(points_, 1))
    throw std::invalid_argument("device lattice: the block's channels lie outside its buffers");
  const auto lattice_points = static_cast<std::uint32_t>(lattice_points_);
  const vk::ShaderDivision by_count(block.channels), by_width(static_cast<std::uint32_t>(std::max(block.width, 1)));
  const VkDeviceSize lattice_bytes = lattice_points_ * block.channels * sizeof(float);
  const auto chunk_range = [&](const vk::Buffer* buffer, std::uint32_t stride, std::size_t chunk) {
    return vk::BufferRange{buffer, chunks_.first(chunk) * stride * sizeof(float), chunks_.size(chunk) * stride * sizeof(float)};
  };

  for (std::size_t p = 0; p < passes_.size(); ++p) {
    const Pass& pass = passes_[p];
    const SplatPush push{lattice_points, block.channels, block.in_stride, block.in_offset,
                         static_cast<std::int32_t>(chunks_.first(pass.chunk)), block.moment, block.width, block.height,
                         p == 0 ? 0u : 1u, by_count.magic, by_count.shift, by_width.magic, by_width.shift};
    const std::array<vk::BufferRange, 5> bindings{{{&ranges_, pass.ranges_offset, ranges_bytes_per_pass_},
                                                   {&entries_},
                                                   {&weights_},
                                                   chunk_range(block.in, block.in_stride, pass.chunk),
                                                   {&lattice_a_, 0, lattice_bytes}}};
    stream.dispatch(splat_, bindings, &push, sizeof push, grid_for(context_, lattice_points_ * block.channels), "lattice_splat");
    stream.barrier();
  }
  const vk::Buffer* from = &lattice_a_;
  const vk::Buffer* to = &lattice_b_;
  for (std::uint32_t direction = 0; direction < vertices_per_point_; ++direction) {
    const BlurPush push{lattice_points, block.channels, vertices_per_point_, direction, by_count.magic, by_count.shift};
    const std::array<vk::BufferRange, 3> bindings{{{&neighbours_}, {from, 0, lattice_bytes}, {to, 0, lattice_bytes}}};
    stream.dispatch(blur_, bindings, &push, sizeof push, grid_for(context_, lattice_points_ * block.channels), "lattice_blur");
    stream.barrier();
    std::swap(from, to);
  }
  for (std::size_t chunk = 0; chunk < chunks_.count(); ++chunk) {
    const SlicePush push{static_cast<std::uint32_t>(chunks_.first(chunk)), static_cast<std::uint32_t>(chunks_.size(chunk)),
                         block.channels, block.out_stride, block.out_offset, vertices_per_point_, by_count.magic, by_count.shift};
    const std::array<vk::BufferRange, 5> bindings{{{&vertices_},
                                                   {&weights_},
                                                   {from, 0, lattice_bytes},
                                                   {&normaliser_},
                                                   chunk_range(block.out, block.out_stride, chunk)}};
    stream.dispatch(slice_, bindings, &push, sizeof push, grid_for(context_, chunks_.size(chunk) * block.channels), "lattice_slice");
  }
}

std::vector<float> DeviceLattice::filter_normalised(std::span<const float> in, int channels) {
  const std::size_t expected = points_ * static_cast<std::size_t>(std::max(channels, 0));
  if (channels < 1 || in.size() != expected)
    throw std::invalid_argument("device lattice: filter expects " + std::to_string(points_) + " points x " +
                                std::to_string(channels) + " channels");
  const auto uc = static_cast<std::uint32_t>(channels);
  const auto blocks = static_cast<std::uint32_t>((channels + block_channels_ - 1) / block_channels_);
  vk::CommandStream stream(context_, blocks * dispatches_per_block());
  const vk::Buffer values = upload_to_device(context_, stream, in);
  vk::Buffer out(context_, std::max<std::size_t>(expected, 1) * sizeof(float), vk::MemoryUse::device);
  stream.begin();
  for (std::uint32_t first = 0; first < uc; first += static_cast<std::uint32_t>(block_channels_)) {
    const std::uint32_t count = std::min(static_cast<std::uint32_t>(block_channels_), uc - first);
    record(stream, {&values, uc, first, &out, uc, first, count, 0, 0, 0});
    stream.barrier();
  }
  stream.submit_and_wait();
  std::vector<float> result(expected);
  download_from_device(context_, stream, out, std::as_writable_bytes(std::span(result)));
  return result;
}

}  // namespace matchboost
