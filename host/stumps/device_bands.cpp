#include "host/stumps/device_bands.hpp"

#include <algorithm>
#include <cstring>

namespace matchboost {

DeviceBands::DeviceBands(const vk::Context& context, std::span<const GpuStump> stumps, std::size_t tail_bytes,
                         std::size_t band_bytes)
    : stump_bytes_(std::max<std::size_t>(stumps.size(), 1) * sizeof(GpuStump)),
      upload_(context, stump_bytes_, vk::MemoryUse::upload),
      device_stumps_(context, stump_bytes_ + tail_bytes, vk::MemoryUse::device),
      acc_(context, band_bytes, vk::MemoryUse::device),
      download_(context, band_bytes, vk::MemoryUse::download),
      host_(band_bytes / sizeof(std::int32_t)) {
  std::memcpy(upload_.mapped(), stumps.data(), stumps.size_bytes());
  upload_.flush(0, upload_.size());
}

void DeviceBands::begin(vk::CommandStream& stream, const DeviceCells& cells, bool first_band, std::size_t acc_bytes,
                        const DeviceCells::Band& cell_band) const {
  stream.begin();
  if (first_band) {
    stream.copy(upload_, 0, device_stumps_, 0, stump_bytes_, "upload stumps");
    cells.upload(stream);  // the candidates too
  }
  stream.fill_zero(acc_, 0, acc_bytes);
  stream.fill_zero(cells.sums(), 0, cell_band.bytes);
}

void DeviceBands::finish(vk::CommandStream& stream, const DeviceCells& cells, bool any_cells, int row_begin, int row_end,
                         std::size_t acc_bytes, std::initializer_list<std::string_view> kernel_labels,
                         CostVolumeStats& stats, const BandConsumer& consume) {
  if (any_cells) {
    cells.spread(stream, row_begin, row_end, acc_, acc_bytes);
    ++stats.dispatches;
  }
  stream.barrier();
  stream.copy(acc_, 0, download_, 0, acc_bytes, "download");
  stream.barrier();
  stream.submit_and_wait();
  for (const vk::KernelTime& t : stream.times())
    if (std::find(kernel_labels.begin(), kernel_labels.end(), t.label) != kernel_labels.end()) stats.kernel_ms += t.ms;
  download_.invalidate(0, acc_bytes);
  std::memcpy(host_.data(), download_.mapped(), acc_bytes);
  consume(row_begin, row_end, std::span<const std::int32_t>(host_.data(), acc_bytes / sizeof(std::int32_t)));
  ++stats.bands;
}

}  // namespace matchboost
