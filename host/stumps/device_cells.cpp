#include "host/stumps/device_cells.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

constexpr std::uint32_t kSpreadGroup = 64;  // local_size_x of cell_spread.comp

struct SpreadPush {
  std::int32_t width, height, grid_width, cell, candidate_count, offset_count, row_begin, cell_row_begin;
};

template <typename T>
std::size_t bytes_of(const std::vector<T>& v) {
  return v.size() * sizeof(T);
}

}  // namespace

DeviceCells::DeviceCells(const vk::Context& context, std::span<const CandidateOffset> candidates, int cell, int width,
                         int height, int grid_width, int max_band_rows, std::uint64_t binding_limit)
    : context_(&context),
      cells_(cell_candidates(candidates, cell)),
      candidates_(candidates.begin(), candidates.end()),
      width_(width),
      height_(height),
      grid_width_(grid_width),
      pipeline_(context, {"cell_spread", 4, sizeof(SpreadPush), {},
                          {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_SINT), vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_UINT),
                           vk::ReadOnlyBinding::texels(2, VK_FORMAT_R32G32_SINT)}}) {
  const int max_cell_rows = (max_band_rows + cell - 1) / cell + 1;  // a band that starts mid-cell touches one more
  const std::uint64_t sums_bytes = static_cast<std::uint64_t>(max_cell_rows) * static_cast<std::uint64_t>(grid_width) *
                                   cells_.offsets.size() * sizeof(std::int32_t);
  if (sums_bytes > binding_limit)
    throw std::runtime_error("cost volume: the cell sums of a band (" + std::to_string(sums_bytes) +
                             " bytes) exceed the device's largest binding");
  const std::size_t index_bytes = bytes_of(cells_.index), candidate_bytes = bytes_of(candidates_),
                    offset_bytes = bytes_of(cells_.offsets);
  staging_ = vk::Buffer(context, index_bytes + candidate_bytes + offset_bytes, vk::MemoryUse::upload);
  auto* out = static_cast<unsigned char*>(staging_.mapped());
  std::memcpy(out, cells_.index.data(), index_bytes);
  std::memcpy(out + index_bytes, candidates_.data(), candidate_bytes);
  std::memcpy(out + index_bytes + candidate_bytes, cells_.offsets.data(), offset_bytes);
  staging_.flush(0, staging_.size());
  index_ = vk::Buffer(context, index_bytes, vk::MemoryUse::device);
  candidate_list_ = vk::Buffer(context, candidate_bytes, vk::MemoryUse::device);
  offsets_ = vk::Buffer(context, offset_bytes, vk::MemoryUse::device);
  sums_ = vk::Buffer(context, sums_bytes, vk::MemoryUse::device);
}

DeviceCells::Band DeviceCells::band(int row_begin, int row_end) const {
  Band b;
  b.first_row = row_begin / cells_.cell;
  b.rows = (row_end - 1) / cells_.cell + 1 - b.first_row;
  b.bytes = static_cast<VkDeviceSize>(b.rows) * static_cast<VkDeviceSize>(grid_width_) * cells_.offsets.size() *
            sizeof(std::int32_t);
  return b;
}

void DeviceCells::upload(vk::CommandStream& stream) const {
  const VkDeviceSize index_bytes = index_.size(), candidate_bytes = candidate_list_.size();
  stream.copy(staging_, 0, index_, 0, index_bytes, "upload cell offset index");
  stream.copy(staging_, index_bytes, candidate_list_, 0, candidate_bytes, "upload candidates");
  stream.copy(staging_, index_bytes + candidate_bytes, offsets_, 0, offsets_.size(), "upload cell offsets");
}

void DeviceCells::spread(vk::CommandStream& stream, int row_begin, int row_end, const vk::Buffer& acc,
                         VkDeviceSize acc_bytes) const {
  const Band b = band(row_begin, row_end);
  const vk::DeviceInfo& info = context_->info();
  const std::uint64_t groups = (candidates_.size() + kSpreadGroup - 1) / kSpreadGroup;
  if (groups > info.max_workgroup_count[0] || static_cast<std::uint64_t>(width_) > info.max_workgroup_count[1] ||
      static_cast<std::uint64_t>(row_end - row_begin) > info.max_workgroup_count[2])
    throw std::runtime_error("cost volume: " + std::to_string(candidates_.size()) + " candidates, " + std::to_string(width_) +
                             " pixels or " + std::to_string(row_end - row_begin) +
                             " rows per band exceed the device's workgroup limits");
  const SpreadPush push{width_, height_, grid_width_, cells_.cell, static_cast<std::int32_t>(candidates_.size()),
                        offset_count(), row_begin, b.first_row};
  const std::array<vk::BufferRange, 4> bindings{{{&sums_, 0, b.bytes}, {&index_}, {&candidate_list_}, {&acc, 0, acc_bytes}}};
  stream.barrier();
  stream.dispatch(pipeline_, bindings, &push, sizeof push,
                  {static_cast<std::uint32_t>(groups), static_cast<std::uint32_t>(width_),
                   static_cast<std::uint32_t>(row_end - row_begin)},
                  "cell spread");
}

}  // namespace matchboost
