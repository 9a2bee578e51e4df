#pragma once
// A fast CPU evaluation of the stumps, bit-identical to kernels_ref/stumps.hpp (and so
// to the shader). Representations on cells of more than one pixel (the bags of words)
// are evaluated once per cell and cell offset, on the grid, and copied to the pixels
// (kernels_ref/cell_candidates.hpp); what follows then runs at cell 1. Stereo: see
// host/stumps/stumps_fast_stereo.hpp. Other candidates (flow, change): per stump, the box sums of its rectangle at every grid position of
// both images are computed once and converted to float, and the compare-select-add
// then runs over pixels and candidates from those tables. Where a rectangle is cropped
// by the border at either position, the common window differs from the rectangle and
// the stump is evaluated exactly as the reference does (the shared stump.inc rule).

#include "host/stumps/stumps_fast_stereo.hpp"
#include "kernels_ref/stumps.hpp"

namespace matchboost {

// Same contract as accumulate_stumps_ref. Stereo candidate lists (-d, 0) for consecutive d
// take host/stumps/stumps_fast_stereo.hpp's path; `kernel` picks its compiled variant.
void accumulate_stumps_fast(const RepresentationPair& planes, int width, int height, std::span<const StumpSpec> stumps,
                            std::span<const CandidateOffset> candidates, int row_begin, int row_end,
                            std::span<std::int32_t> acc, FastCpuKernel kernel = FastCpuKernel::best);

}  // namespace matchboost
