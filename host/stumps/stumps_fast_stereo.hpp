#pragma once
// The fast CPU evaluation for stereo candidates (candidate k is x2 = x - (d_min + k),
// same row) on integral images at pixel resolution (cell 1; accumulate_stumps_fast
// brings the bags of words here on their cell grid, kernels_ref/cell_candidates.hpp),
// bit-identical to kernels_ref/stumps.hpp:
//  * per row and block of stumps, the box sums of each stump's rectangle (cropped to
//    the rows both positions share, which for stereo are the same rows) at every pixel
//    of both images are computed once, as floats, NaN where the rectangle is cropped
//    by the left or right border;
//  * a branch-free compare-select-add then runs over contiguous disparities, the
//    accumulators of one pixel held in vector registers while a block of stumps
//    streams past (NaN never passes the test);
//  * the candidates a NaN masked follow the reference's rule for cropped windows
//    (stump.inc), from per-row column sums: where only x2 is cropped by the left
//    border, or only x by the right one (nearly all of them), as vectors over
//    contiguous disparities from small per-stump tables; the rest (d < 0 with x2 right of
//    the uncropped pixels, both positions cropped) one by one.
// The vector loops are compiled for AVX2 and for the baseline ISA, chosen at run time.

#include "kernels_ref/stumps.hpp"
#include "util/cpu_dispatch.hpp"

namespace matchboost {

// Whether `candidates` are stereo candidates (-d, 0) for d = d_min, d_min + 1, ...; sets
// d_min if so.
bool is_stereo_range(std::span<const CandidateOffset> candidates, int& d_min);

// Adds sum over `stumps` of h(x, x - d) for d in [d_min, d_min + candidates) to acc, laid
// out as accumulate_stumps_ref lays it out; the caller has checked the inputs
// (check_stump_inputs). Throws std::invalid_argument unless planes.cell is 1 and the
// integral images are width x height.
void accumulate_stumps_fast_stereo(const RepresentationPair& planes, int width, int height,
                                   std::span<const StumpSpec> stumps, int d_min, int candidates, int row_begin,
                                   int row_end, std::span<std::int32_t> acc, FastCpuKernel kernel);

}  // namespace matchboost
