#include "host/sgm/census_device.hpp"

#include "host/stack/channel_chunks.hpp"
#include "host/vk/buffer.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

struct TransformPush {
  std::int32_t width, height, window_width, window_height;
};
struct CostPush {
  std::int32_t width, y_begin, y_end, d_min, disparities;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of both shaders

std::uint32_t groups_for(std::uint64_t items) { return static_cast<std::uint32_t>((items + kGroupSize - 1) / kGroupSize); }

}  // namespace

CensusDeviceKernel::CensusDeviceKernel(const vk::Context& context, std::uint64_t binding_limit)
    : context_(context),
      binding_limit_(effective_binding_limit(context.info().largest_binding(), binding_limit)),
      transform_(context, {"census_transform", 2, sizeof(TransformPush)}),
      cost_(context, {"census_cost", 3, sizeof(CostPush)}) {}

CensusDeviceKernel::~CensusDeviceKernel() = default;

std::vector<std::uint8_t> CensusDeviceKernel::cost_volume(std::span<const std::uint8_t> grey_left,
                                                          std::span<const std::uint8_t> grey_right, int width,
                                                          int height, const CensusWindow& window, int d_min,
                                                          int disparities, int* bands_used) {
  check_census_window(window);
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (grey_left.size() != pixels || grey_right.size() != pixels || width < 1 || height < 1)
    throw std::invalid_argument("census: the image is not width x height");
  if (disparities < 1) throw std::invalid_argument("census cost: no disparities");

  const auto W = static_cast<std::uint64_t>(width), D = static_cast<std::uint64_t>(disparities);
  const std::uint64_t alignment = std::max<std::uint64_t>(4, context_.info().binding_offset_alignment());
  // Bands start on a binding offset alignment (so on a whole uint): a multiple of `step` rows.
  const std::uint64_t row_bytes = W * D;
  const std::uint64_t step = alignment / std::gcd(row_bytes, alignment);
  const auto rows = static_cast<std::uint64_t>(height);
  const std::uint64_t band_rows =
      rows * row_bytes + alignment <= binding_limit_ ? rows : (binding_limit_ - alignment) / row_bytes / step * step;
  if (band_rows == 0)
    throw std::runtime_error("census cost: " + std::to_string(step) + " rows of " + std::to_string(width) + " x " +
                             std::to_string(disparities) + " bytes exceed the device's binding limit of " +
                             std::to_string(binding_limit_) + " bytes");
  const auto rows_per_band = static_cast<int>(band_rows);
  const int bands = (height + rows_per_band - 1) / rows_per_band;
  if (bands_used) *bands_used = bands;

  const std::uint64_t grey_bytes = vk::round_up(pixels, 4), census_bytes = pixels * 8;
  const std::uint64_t volume_bytes = vk::round_up(pixels * D, 4);
  vk::Buffer upload(context_, 2 * grey_bytes, vk::MemoryUse::upload);
  auto* staged = static_cast<std::uint8_t*>(upload.mapped());
  std::memset(staged, 0, 2 * grey_bytes);
  std::memcpy(staged, grey_left.data(), pixels);
  std::memcpy(staged + grey_bytes, grey_right.data(), pixels);
  upload.flush(0, 2 * grey_bytes);
  vk::Buffer greys(context_, 2 * vk::round_up(grey_bytes, alignment), vk::MemoryUse::device);
  vk::Buffer census(context_, 2 * vk::round_up(census_bytes, alignment), vk::MemoryUse::device);
  vk::Buffer volume(context_, volume_bytes, vk::MemoryUse::device);
  vk::Buffer download(context_, volume_bytes, vk::MemoryUse::download);
  const std::uint64_t grey_slot = vk::round_up(grey_bytes, alignment), census_slot = vk::round_up(census_bytes, alignment);

  const std::uint32_t max_groups = context_.info().max_workgroup_count[0];
  const auto dispatches = static_cast<std::uint32_t>(bands + 2);
  vk::CommandStream stream(context_, dispatches);
  stream.begin();
  stream.copy(upload, 0, greys, 0, grey_bytes, "upload");
  stream.copy(upload, grey_bytes, greys, grey_slot, grey_bytes, "upload");
  stream.barrier();
  const TransformPush transform_push{width, height, window.width, window.height};
  for (std::uint64_t image = 0; image < 2; ++image) {
    const std::array<vk::BufferRange, 2> bindings{{{&greys, image * grey_slot, grey_bytes},
                                                   {&census, image * census_slot, census_bytes}}};
    stream.dispatch(transform_, bindings, &transform_push, sizeof transform_push,
                      {groups_for(W), static_cast<std::uint32_t>(height), 1}, "census_transform");
  }
  stream.barrier();
  for (int band = 0; band < bands; ++band) {
    const int y_begin = band * rows_per_band, y_end = std::min(height, y_begin + rows_per_band);
    const std::uint64_t offset = static_cast<std::uint64_t>(y_begin) * row_bytes;
    const std::uint64_t bytes = std::min(volume_bytes - offset, vk::round_up(static_cast<std::uint64_t>(y_end - y_begin) * row_bytes, 4));
    const CostPush push{width, y_begin, y_end, d_min, disparities};
    const std::array<vk::BufferRange, 3> bindings{{{&census, 0, census_bytes},
                                                   {&census, census_slot, census_bytes},
                                                   {&volume, offset, bytes}}};
    const std::uint32_t groups = groups_for(bytes / 4), per_row = std::min(groups, max_groups);
    stream.dispatch(cost_, bindings, &push, sizeof push, {per_row, (groups + per_row - 1) / per_row, 1}, "census_cost");
  }
  stream.barrier();
  stream.copy(volume, 0, download, 0, volume_bytes, "download");
  stream.barrier();
  stream.submit_and_wait();
  download.invalidate(0, volume_bytes);
  std::vector<std::uint8_t> cost(pixels * D);
  std::memcpy(cost.data(), download.mapped(), cost.size());
  return cost;
}

}  // namespace matchboost
