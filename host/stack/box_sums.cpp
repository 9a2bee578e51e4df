#include "host/stack/box_sums.hpp"

#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

// Mirrors `struct Query` in box_sums.comp (std430: eight 4-byte members).
struct GpuQuery {
  std::int32_t px, py, x0, y0, x1, y1;
  std::uint32_t channel, pad;
};
struct Push {
  std::int32_t grid_width, grid_height;
  std::uint32_t query_count;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of box_sums.comp

}  // namespace

BoxSumKernel::BoxSumKernel(const vk::Context& context, std::uint64_t binding_limit)
    : context_(context),
      binding_limit_(effective_binding_limit(context.info().largest_binding(), binding_limit)),
      pipeline_(context, {"box_sums", 3, sizeof(Push), {}}),
      stream_(context, 4) {}

void BoxSumKernel::run_resident(const vk::Buffer& planes, const IntegralShape& shape, std::uint32_t first_channel,
                                std::span<const BoxQuery> queries, std::span<const std::size_t> indices,
                                std::span<BoxSumResult> results) {
  const std::size_t max_queries = std::min<std::size_t>(binding_limit_ / sizeof(GpuQuery),
                                                        std::size_t{context_.info().max_workgroup_count[0]} * kGroupSize);
  for (std::size_t begin = 0; begin < indices.size(); begin += max_queries) {
    const std::size_t count = std::min(max_queries, indices.size() - begin);
    const std::size_t query_bytes = count * sizeof(GpuQuery), result_bytes = count * sizeof(BoxSumResult);
    vk::Buffer query_upload(context_, query_bytes, vk::MemoryUse::upload);
    auto* gpu_queries = static_cast<GpuQuery*>(query_upload.mapped());
    for (std::size_t k = 0; k < count; ++k) {
      const BoxQuery& q = queries[indices[begin + k]];
      gpu_queries[k] = {q.px, q.py, q.rect.x0, q.rect.y0, q.rect.x1, q.rect.y1, q.channel - first_channel, 0u};
    }
    query_upload.flush(0, query_bytes);
    vk::Buffer device_queries(context_, query_bytes, vk::MemoryUse::device);
    vk::Buffer device_results(context_, result_bytes, vk::MemoryUse::device);
    vk::Buffer download(context_, result_bytes, vk::MemoryUse::download);

    const Push push{shape.grid_width(), shape.grid_height(), static_cast<std::uint32_t>(count)};
    const std::array<vk::BufferRange, 3> bindings{{{&planes}, {&device_queries}, {&device_results}}};
    stream_.begin();
    stream_.copy(query_upload, 0, device_queries, 0, query_bytes, "upload queries");
    stream_.barrier();
    stream_.dispatch(pipeline_, bindings, &push, sizeof push,
                     {(static_cast<std::uint32_t>(count) + kGroupSize - 1) / kGroupSize, 1, 1}, "box_sums");
    stream_.barrier();
    stream_.copy(device_results, 0, download, 0, result_bytes, "download");
    stream_.barrier();
    stream_.submit_and_wait();
    download.invalidate(0, result_bytes);
    const auto* gpu_results = static_cast<const BoxSumResult*>(download.mapped());
    for (std::size_t k = 0; k < count; ++k) results[indices[begin + k]] = gpu_results[k];
  }
}

std::vector<BoxSumResult> BoxSumKernel::run(const IntegralPlanes& integral, std::span<const BoxQuery> queries) {
  std::vector<BoxSumResult> results(queries.size());
  if (queries.empty()) return results;
  const IntegralShape& shape = integral.shape;
  for (const BoxQuery& q : queries)
    if (q.channel >= static_cast<std::uint32_t>(shape.channels))
      throw std::out_of_range("box query on channel " + std::to_string(q.channel) + " of a " +
                              std::to_string(shape.channels) + "-channel integral image");

  const std::size_t plane_bytes = shape.plane_size() * sizeof(std::uint32_t);
  const ChannelChunks chunks =
      plan_channel_chunks(shape.channels, plane_bytes, 0, binding_limit_, UINT32_MAX, "box sums");
  for (int chunk = 0; chunk < chunks.count(); ++chunk) {
    const auto first = static_cast<std::uint32_t>(chunks.first(chunk));
    const auto n = static_cast<std::uint32_t>(chunks.size(chunk));
    std::vector<std::size_t> indices;
    for (std::size_t i = 0; i < queries.size(); ++i)
      if (queries[i].channel >= first && queries[i].channel < first + n) indices.push_back(i);
    if (indices.empty()) continue;

    const std::size_t sums_bytes = n * plane_bytes;
    vk::Buffer sums_upload(context_, sums_bytes, vk::MemoryUse::upload);
    std::memcpy(sums_upload.mapped(), integral.sums.data() + integral.plane_offset(static_cast<int>(first)), sums_bytes);
    sums_upload.flush(0, sums_bytes);
    vk::Buffer sums(context_, sums_bytes, vk::MemoryUse::device);
    stream_.begin();
    stream_.copy(sums_upload, 0, sums, 0, sums_bytes, "upload integral");
    stream_.submit_and_wait();
    run_resident(sums, shape, first, queries, indices, results);
  }
  return results;
}

}  // namespace matchboost
