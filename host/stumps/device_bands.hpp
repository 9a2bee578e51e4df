#pragma once
// The frame both device cost-volume paths (the general kernel in host/stumps/cost_volume.cpp,
// the stereo passes in host/stumps/stumps_device_stereo.cpp) record around their stump
// dispatches, band by band: the packed stumps uploaded with the first band, the band's
// accumulator and cell sums zeroed, and at its end the bags of words' cell sums spread
// to the pixels, the accumulator downloaded and handed to the consumer.

#include "host/stumps/cost_volume.hpp"
#include "host/stumps/device_cells.hpp"
#include "host/stumps/stump_groups.hpp"
#include "host/vk/buffer.hpp"
#include "host/vk/command_stream.hpp"

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string_view>
#include <vector>

namespace matchboost {

class DeviceBands {
 public:
  // `stumps` are uploaded to the start of stumps(), which has `tail_bytes` more beyond
  // them (uniform blocks are bound whole, so the last group's block may reach past the
  // last stump). Bands hold at most `band_bytes` of accumulator.
  DeviceBands(const vk::Context& context, std::span<const GpuStump> stumps, std::size_t tail_bytes, std::size_t band_bytes);

  const vk::Buffer& stumps() const { return device_stumps_; }
  const vk::Buffer& accumulator() const { return acc_; }

  // Begins the band's recording: on the first band the stumps' and the cells' upload,
  // then the zeroing of `acc_bytes` of the accumulator and of the cell band's sums.
  void begin(vk::CommandStream& stream, const DeviceCells& cells, bool first_band, std::size_t acc_bytes,
             const DeviceCells::Band& cell_band) const;

  // Ends it: the spread of the cell sums when a group ran on the cells, the download,
  // the submission; adds the time of the dispatches labelled one of `kernel_labels` to
  // stats.kernel_ms, counts the band and hands rows [row_begin, row_end) to `consume`.
  void finish(vk::CommandStream& stream, const DeviceCells& cells, bool any_cells, int row_begin, int row_end,
              std::size_t acc_bytes, std::initializer_list<std::string_view> kernel_labels, CostVolumeStats& stats,
              const BandConsumer& consume);

 private:
  std::size_t stump_bytes_;
  vk::Buffer upload_, device_stumps_, acc_, download_;
  std::vector<std::int32_t> host_;
};

}  // namespace matchboost
