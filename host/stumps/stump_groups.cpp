#include "host/stumps/stump_groups.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace matchboost {

StumpBlocks stump_blocks(const vk::DeviceInfo& info, std::size_t loop_limit) {
  StumpBlocks blocks;
  blocks.alignment = stump_alignment(info.binding_offset_alignment());
  const std::size_t limit = std::min<std::size_t>(loop_limit, info.max_uniform_buffer_range / sizeof(GpuStump));
  blocks.per_group = limit / blocks.alignment * blocks.alignment;
  if (blocks.per_group == 0)
    throw std::runtime_error("cost volume: the device's loop budget or uniform buffers hold fewer stumps than one aligned group");
  return blocks;
}

StumpUpload group_stumps(const RepresentationStack& image1, const RepresentationStack& image2,
                         const StumpsByRepresentation& stumps, std::size_t alignment_stumps, std::size_t max_per_group) {
  // Groups after the first of a chunk must start aligned too.
  alignment_stumps = std::max<std::size_t>(1, alignment_stumps);
  max_per_group = std::max(alignment_stumps, max_per_group / alignment_stumps * alignment_stumps);
  check_stump_channels(image1, stumps);
  StumpUpload out;
  for (int r = 0; r < kRepresentations; ++r) {
    const auto rep = static_cast<Representation>(r);
    const auto chunks1 = image1.device_chunks(rep), chunks2 = image2.device_chunks(rep);
    for (std::size_t k = 0; k < chunks1.size(); ++k) {
      while (out.stumps.size() % alignment_stumps != 0) out.stumps.push_back({});
      const std::size_t begin = out.stumps.size();
      for (const StumpSpec& s : stumps[static_cast<std::size_t>(r)])
        if (s.channel >= chunks1[k].first && s.channel < chunks1[k].first + chunks1[k].count)
          out.stumps.push_back({s.rect.x0, s.rect.y0, s.rect.x1, s.rect.y1, s.channel - chunks1[k].first, s.threshold,
                                s.a, s.b, s.absolute ? 1u : 0u, 0u, {}});
      for (std::size_t at = begin; at < out.stumps.size(); at += max_per_group)
        out.groups.push_back({r, chunks1[k], chunks2[k], at, std::min(max_per_group, out.stumps.size() - at)});
    }
  }
  return out;
}

}  // namespace matchboost
