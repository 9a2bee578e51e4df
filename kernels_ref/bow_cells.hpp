#pragma once
// Bag-of-words histograms on the cell grid from soft assignments: the reference of
// shaders/stack/bow_cells.comp. Their integral images (integral_image_ref at cell size 1) are
// bit-identical to integral_image_ref of the per-pixel weight planes at cell size k.

#include "kernels_ref/integral.hpp"
#include "kernels_ref/soft_assign.hpp"

namespace matchboost {

// Planes of the cell grid (ceil(width / cell) x ceil(height / cell)), one per word in
// [first_word, first_word + word_count): the sum of the pixels' fixed-point weights.
ChannelPlanes bow_cell_histograms_ref(const SoftAssignment& assignment, int width, int height, int cell,
                                      int first_word, int word_count);

}  // namespace matchboost
