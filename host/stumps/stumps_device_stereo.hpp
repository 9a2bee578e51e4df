#pragma once
// Stereo cost volumes on the Vulkan device, three passes per block of stumps:
// shaders/stumps/stump_tables.comp computes each stump's box sums at every pixel of a band of
// rows of both images, shaders/stumps/stumps_stereo.comp runs the compare-select-add with the
// accumulators of 8 pixels x 16 disparities per invocation for every test whose
// rectangle is uncropped, and shaders/stumps/stumps_stereo_border.comp adds the tests the
// image border crops (host/stumps/stereo_border.hpp). The bags of words run the passes on
// their cells (one test per cell and cell offset; see kernels_ref/cell_candidates.hpp)
// and shaders/stumps/cell_spread.comp copies the sums to the pixels. Bit-identical to
// kernels_ref/stumps.hpp. compute_cost_volume uses it for stereo candidate lists; flow
// and change use the general kernel shaders/stumps/stumps.comp.

#include "host/stumps/cost_volume.hpp"

namespace matchboost {

// `candidates`: a stereo list (x2 = x - d for consecutive d; is_stereo_range), else
// std::invalid_argument. Bands as compute_cost_volume
// describes them; work is split to the device's binding range, workgroup counts and
// loop budget (DeviceInfo::max_shader_loop_iterations). `max_stumps_per_dispatch` > 0
// lowers the split point (tests use it to force several dispatches).
void run_device_stereo(const vk::Context& context, const RepresentationStack& image1, const RepresentationStack& image2,
                       const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates,
                       const BandConsumer& consume, int rows_per_band, std::uint64_t binding_limit, CostVolumeStats& stats,
                       std::size_t max_stumps_per_dispatch = 0);

}  // namespace matchboost
