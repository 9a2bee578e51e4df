#include "host/sgm/sgm_device.hpp"

#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

struct PathPush {
  std::int32_t width, height, disparities;
  std::int32_t p1, p2;
  std::int32_t dx, dy;
  std::int32_t y_begin, y_end;
  std::uint32_t cost_base, sum_base, continues;
};


// A band's binding: from `start` (bytes into the volume) rounded down to the offset
// alignment, `bytes` long, rounded up to whole uints; `base` the start within it.
struct BandBinding {
  std::uint64_t offset = 0, bytes = 0, base_bytes = 0;
};
BandBinding band_binding(std::uint64_t start, std::uint64_t length, std::uint64_t alignment) {
  BandBinding b;
  b.offset = start / alignment * alignment;
  b.base_bytes = start - b.offset;
  b.bytes = vk::round_up(b.base_bytes + length, 4);
  return b;
}

}  // namespace

SgmDeviceKernel::SgmDeviceKernel(const vk::Context& context, std::uint64_t binding_limit, std::uint32_t lanes)
    : context_(context),
      binding_limit_(effective_binding_limit(context.info().largest_binding(), binding_limit)),
      lanes_(lanes != 0 ? lanes : context.info().is_lavapipe() ? 16u : 32u) {}

SgmDeviceKernel::~SgmDeviceKernel() = default;

const vk::ComputePipeline& SgmDeviceKernel::pipeline(std::uint32_t per_lane) {
  auto it = pipelines_.find(per_lane);
  if (it == pipelines_.end())
    it = pipelines_.emplace(per_lane, vk::ComputePipeline(context_, {"sgm_paths", 5, sizeof(PathPush), {lanes_, per_lane}}))
             .first;
  return it->second;
}

SgmSums SgmDeviceKernel::aggregate(std::span<const std::uint8_t> cost, std::span<const std::uint8_t> grey, int width,
                                   int height, int disparities, const SgmParams& params, SgmRunStats* stats) {
  check_sgm_input(cost, grey, width, height, disparities, params);
  const auto start = std::chrono::steady_clock::now();
  const vk::DeviceInfo& info = context_.info();
  const auto W = static_cast<std::uint64_t>(width), D = static_cast<std::uint64_t>(disparities);
  const std::uint64_t alignment = std::max<std::uint64_t>(4, info.binding_offset_alignment());

  // Bands: as many rows as keep a band's sums (the larger binding) within the limit.
  const std::uint64_t sum_row_bytes = W * D * 2;
  if (sum_row_bytes + 2 * alignment > binding_limit_)
    throw std::runtime_error("SGM: one row of sums (" + std::to_string(width) + " x " + std::to_string(disparities) +
                             " x 2 bytes) exceeds the device's binding limit of " + std::to_string(binding_limit_) + " bytes");
  const int rows_per_band =
      static_cast<int>(std::min<std::uint64_t>(static_cast<std::uint64_t>(height), (binding_limit_ - 2 * alignment) / sum_row_bytes));
  const int bands = (height + rows_per_band - 1) / rows_per_band;

  const std::uint32_t per_lane = static_cast<std::uint32_t>((D + lanes_ - 1) / lanes_);
  // Loop iterations per invocation (DeviceInfo::max_shader_loop_iterations): per step of
  // the longest line, its disparities and the lanes' minima, and once more on entry.
  const std::uint64_t longest = static_cast<std::uint64_t>(std::max(width, rows_per_band));
  const std::uint64_t iterations = (longest + 2) * (per_lane + lanes_ + 1);
  if (info.max_shader_loop_iterations != 0 && iterations > info.max_shader_loop_iterations)
    throw std::runtime_error("SGM: a path line of " + std::to_string(longest) + " pixels at " +
                             std::to_string(disparities) + " disparities needs ~" + std::to_string(iterations) +
                             " loop iterations per invocation, above " + info.name + "'s limit of " +
                             std::to_string(info.max_shader_loop_iterations));

  const std::uint64_t cost_bytes = vk::round_up(cost.size(), 4), sum_bytes = vk::round_up(cost.size() * 2, 4);
  const std::uint64_t grey_bytes = vk::round_up(grey.size(), 4);
  const std::uint64_t carry_slot = vk::round_up(W * D * 4, alignment);
  vk::Buffer device_cost(context_, cost_bytes + alignment, vk::MemoryUse::device);
  vk::Buffer device_sum(context_, sum_bytes + alignment, vk::MemoryUse::device);
  vk::Buffer device_grey(context_, grey_bytes, vk::MemoryUse::device);
  vk::Buffer carry(context_, 2 * carry_slot, vk::MemoryUse::device);

  const auto dispatches = static_cast<std::uint32_t>(kSgmPaths * bands + 4);
  vk::CommandStream stream(context_, dispatches);
  SgmRunStats local;
  local.bands = bands;
  const auto add_times = [&] {
    for (const vk::KernelTime& t : stream.times()) (t.label == "sgm_paths" ? local.kernel_ms : local.transfer_ms) += t.ms;
  };
  {
    vk::Buffer upload(context_, cost_bytes + grey_bytes, vk::MemoryUse::upload);
    auto* staged = static_cast<std::uint8_t*>(upload.mapped());
    std::memset(staged, 0, cost_bytes + grey_bytes);
    std::memcpy(staged, cost.data(), cost.size());
    std::memcpy(staged + cost_bytes, grey.data(), grey.size());
    upload.flush(0, cost_bytes + grey_bytes);

    stream.begin();
    stream.copy(upload, 0, device_cost, 0, cost_bytes, "upload");
    stream.copy(upload, cost_bytes, device_grey, 0, grey_bytes, "upload");
    stream.fill_zero(device_sum, 0, device_sum.size());
    stream.barrier();
    const vk::ComputePipeline& passes = pipeline(per_lane);
    for (const SgmDirection r : kSgmDirections) {
      for (int i = 0; i < bands; ++i) {
        const int band = r.dy >= 0 ? i : bands - 1 - i;  // in path order
        const int y_begin = band * rows_per_band, y_end = std::min(height, y_begin + rows_per_band);
        const auto rows = static_cast<std::uint64_t>(y_end - y_begin);
        const std::uint64_t first = static_cast<std::uint64_t>(y_begin) * W * D;
        const BandBinding c = band_binding(first, rows * W * D, alignment);
        const BandBinding s = band_binding(first * 2, rows * W * D * 2, alignment);
        const PathPush push{width, height, disparities, params.p1, params.p2, r.dx, r.dy, y_begin, y_end,
                            static_cast<std::uint32_t>(c.base_bytes), static_cast<std::uint32_t>(s.base_bytes / 2),
                            r.dy != 0 && i > 0 ? 1u : 0u};
        const std::uint64_t carry_in = static_cast<std::uint64_t>((i + 1) % 2) * carry_slot;
        const std::uint64_t carry_out = static_cast<std::uint64_t>(i % 2) * carry_slot;
        const std::array<vk::BufferRange, 5> bindings{{{&device_cost, c.offset, c.bytes},
                                                       {&device_grey, 0, grey_bytes},
                                                       {&device_sum, s.offset, s.bytes},
                                                       {&carry, carry_in, carry_slot},
                                                       {&carry, carry_out, carry_slot}}};
        const int lines = r.dy == 0 ? static_cast<int>(rows) : width + (r.dx != 0 ? static_cast<int>(rows) - 1 : 0);
        stream.dispatch(passes, bindings, &push, sizeof push, {static_cast<std::uint32_t>(lines), 1, 1}, "sgm_paths");
        stream.barrier();
      }
    }
    stream.submit_and_wait();
    add_times();
  }

  SgmSums sum(cost.size());
  {
    vk::Buffer download(context_, sum_bytes, vk::MemoryUse::download);
    stream.begin();
    stream.copy(device_sum, 0, download, 0, sum_bytes, "download");
    stream.barrier();
    stream.submit_and_wait();
    add_times();
    download.invalidate(0, sum_bytes);
    std::memcpy(sum.data(), download.mapped(), sum.size() * sizeof(std::uint16_t));
  }
  local.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (stats) *stats = local;
  return sum;
}

}  // namespace matchboost
