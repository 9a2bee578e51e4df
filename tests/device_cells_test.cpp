// shaders/stumps/cell_spread.comp (through DeviceCells) against its reference,
// kernels_ref/cell_candidates.hpp's add_cell_sums, bit for bit.

#include "host/stumps/device_cells.hpp"
#include "kernels_ref/cell_candidates.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace matchboost {
namespace {

class DeviceCellsTest : public testing::VulkanTest {};

// Random cell sums (any int32: the additions wrap) spread into a random accumulator,
// for flow offsets in both directions on cells of 3 pixels, an image of partial cells
// and a band of rows that starts and ends inside a cell.
TEST_F(DeviceCellsTest, SpreadEqualsTheReferenceBitForBit) {
  const vk::Context& context = testing::vulkan();
  const int width = 23, height = 17, cell = 3, grid_width = 8, row_begin = 4, row_end = 14;
  std::vector<CandidateOffset> candidates;
  for (int dy = -4; dy <= 4; dy += 2)
    for (int dx = -5; dx <= 5; dx += 5) candidates.push_back({dx, dy});
  const DeviceCells cells(context, candidates, cell, width, height, grid_width, row_end - row_begin,
                          context.info().largest_binding());
  const DeviceCells::Band band = cells.band(row_begin, row_end);
  ASSERT_EQ(band.first_row, 1);
  ASSERT_EQ(band.rows, 4);

  testing::Random random(5);
  std::vector<std::int32_t> sums(static_cast<std::size_t>(band.bytes / sizeof(std::int32_t)));
  for (std::int32_t& v : sums) v = static_cast<std::int32_t>(random.next());
  std::vector<std::int32_t> acc(static_cast<std::size_t>(row_end - row_begin) * width * candidates.size());
  for (std::int32_t& v : acc) v = static_cast<std::int32_t>(random.next());

  const std::size_t sum_bytes = sums.size() * sizeof(std::int32_t), acc_bytes = acc.size() * sizeof(std::int32_t);
  vk::Buffer upload(context, sum_bytes + acc_bytes, vk::MemoryUse::upload);
  std::memcpy(upload.mapped(), sums.data(), sum_bytes);
  std::memcpy(static_cast<unsigned char*>(upload.mapped()) + sum_bytes, acc.data(), acc_bytes);
  upload.flush(0, upload.size());
  vk::Buffer device_acc(context, acc_bytes, vk::MemoryUse::device);
  vk::Buffer download(context, acc_bytes, vk::MemoryUse::download);
  vk::CommandStream stream(context, 8);
  stream.begin();
  cells.upload(stream);
  stream.copy(upload, 0, cells.sums(), 0, sum_bytes, "upload sums");
  stream.copy(upload, sum_bytes, device_acc, 0, acc_bytes, "upload accumulator");
  cells.spread(stream, row_begin, row_end, device_acc, acc_bytes);
  stream.barrier();
  stream.copy(device_acc, 0, download, 0, acc_bytes, "download");
  stream.barrier();
  stream.submit_and_wait();
  download.invalidate(0, acc_bytes);
  std::vector<std::int32_t> device(acc.size());
  std::memcpy(device.data(), download.mapped(), acc_bytes);

  add_cell_sums(cells.cells(), candidates, width, height, grid_width, row_begin, row_end, band.first_row, sums, acc);
  EXPECT_EQ(device, acc);
  std::size_t outside = 0;  // candidates that leave the image keep their value: they exist here
  for (int y = row_begin; y < row_end; ++y)
    for (int x = 0; x < width; ++x)
      for (const CandidateOffset o : candidates) outside += !candidate_inside(x, y, o, width, height);
  EXPECT_GT(outside, 0u);
}

}  // namespace
}  // namespace matchboost
