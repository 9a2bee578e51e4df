#pragma once
// The stumps as the device kernels read them (shaders/stumps*.comp, stump_tables.comp):
// packed per representation and per device chunk of its channels, in groups that start
// at aligned binding offsets and stay within a size the caller picks (the driver's loop
// budget).

#include "host/stack/representation_stack.hpp"
#include "host/stumps/cost_volume.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace matchboost {

// Mirrors `struct Stump` in shaders/include/stump_struct.inc: twelve 4-byte members, so
// that std430 (storage buffers) and std140 (uniform buffers) lay an array out alike.
struct GpuStump {
  std::int32_t x0, y0, x1, y1;
  std::uint32_t channel;  // relative to the chunk's first channel
  float threshold;
  std::int32_t a, b;
  std::uint32_t absolute;  // 1: the test is on |S1 - S2|
  std::uint32_t slot = 0;  // the stereo border pass's sorted copies: the stump's place in its group
  std::uint32_t padding[2];
};
static_assert(sizeof(GpuStump) == 48);

// The smallest stump count whose bytes are a multiple of a binding offset alignment (a
// power of two): groups start at multiples of it.
inline std::size_t stump_alignment(std::uint64_t min_offset_alignment) {
  const std::size_t bytes = std::max<std::size_t>(1, static_cast<std::size_t>(min_offset_alignment));
  return bytes / std::gcd(bytes, sizeof(GpuStump));
}

// How the stump kernels bind a group: a uniform buffer of `per_group` stumps (the
// shaders' BLOCK; a group reads only its own count, and the device buffer holds bytes()
// more past its last group so that every binding has that size), at an offset that is
// a multiple of `alignment` stumps.
struct StumpBlocks {
  std::size_t alignment = 1;
  std::size_t per_group = 1;  // a multiple of alignment
  std::size_t bytes() const { return per_group * sizeof(GpuStump); }
};

// At most `loop_limit` stumps (what one dispatch may loop over) and what
// maxUniformBufferRange holds, rounded down to whole aligned runs; throws if that is none.
StumpBlocks stump_blocks(const vk::DeviceInfo& info, std::size_t loop_limit);

struct StumpGroup {
  int representation = 0;
  RepresentationStack::DeviceChunkView chunk1, chunk2;
  std::size_t first = 0, count = 0;  // range in StumpUpload::stumps
};

struct StumpUpload {
  std::vector<GpuStump> stumps;
  std::vector<StumpGroup> groups;
};

// Groups of at most `max_per_group` stumps (rounded down to a multiple of
// `alignment_stumps`, at least one), each starting at a multiple of `alignment_stumps`. Throws std::out_of_range for a stump whose channel the
// representation does not have.
StumpUpload group_stumps(const RepresentationStack& image1, const RepresentationStack& image2,
                         const StumpsByRepresentation& stumps, std::size_t alignment_stumps, std::size_t max_per_group);

}  // namespace matchboost
