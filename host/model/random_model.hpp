#pragma once
// A seeded random classifier, for tests and benchmarks: the shape of a trained model
// (paper, "Implementation details": 200 random rectangles per representation, 5000
// stumps) with random parameters, the same for a seed on every platform.

#include "host/codebook/codebook.hpp"
#include "host/model/model.hpp"
#include "util/splitmix64.hpp"

#include <cstdint>
#include <vector>

namespace matchboost::model {

struct RandomModelParams {
  std::uint64_t seed = 1;
  int stumps = 5000;                        // >= 0
  int rectangles_per_representation = 200;  // >= 1 (the paper samples 200 per representation)
  // Rectangles: offsets are from the pixel's cell (bags of words, in cells) or from the
  // pixel (texton_mean, in pixels), sizes are integers in [1, max_size], per axis.
  // Placement corner: the top-left corner is offset by an integer in [-max_offset,
  // max_offset], so the rectangles lean right and down (centres from -max_offset
  // to max_offset + (max_size - 1) / 2, about max_size / 4 on average).
  // Placement centred: the centre is offset by an integer in [-max_offset, max_offset]
  // (an even side puts it half a unit either way, by a fair coin), so the set is
  // symmetric about the pixel, as the paper's "rectangles surrounding the pixel" reads.
  enum class Placement { corner, centred };
  Placement placement = Placement::corner;
  // Sizes uniform: every side in [1, max_size] equally likely, so few rectangles are
  // small (a side of at most 3 in both axes: 1 in 64 at max_size 24). Octaves: each
  // octave [1], [2, 3], [4, 7], ... equally likely, then uniform within it, about
  // log-uniform: as many small rectangles as large ones.
  enum class Sizes { uniform, octaves };
  Sizes sizes = Sizes::uniform;
  // Share of rectangles centred on the pixel itself (offset 0, sizes as above): with
  // octave sizes, the 1 x 1, 1 x 2, 3 x 3 ... rectangles that read a pixel's own fine
  // evidence, beside the context rectangles around it.
  double pixel_share = 0.0;  // in [0, 1]
  int max_offset_cells = 8;   // >= 0
  int max_size_cells = 8;     // >= 1
  int max_offset_pixels = 24; // >= 0
  int max_size_pixels = 24;   // >= 1
  // Fine channels of the average features (none: the channels of the paper's model).
  features::FineChannelParams fine;
  // Share of stumps that test the absolute difference (so every evaluator is checked on
  // both kinds).
  double absolute_fraction = 0.5;  // in [0, 1]
};

// A valid model (validate()) over `codebooks` (the four bag-of-words vocabularies; they
// fix the channel counts) with cell 4 and:
//  * rectangles_per_representation rectangles per representation, drawn as above;
//  * `stumps` stumps, each with a uniformly random representation, then rectangle and
//    channel of it; theta uniform in [-0.5, 0.5] occurrences per cell (bags of words) or
//    [-10, 10] response units (texton_mean); a and b integers uniform in [-A, A] with
//    A = min(kStumpOne, floor((2^31 - 1) / (2 * stumps))), which keeps the sum of
//    |a| + |b| below 2^31 however many stumps there are;
//  * training_config a JSON object naming the generator and these parameters.
// Deterministic: SplitMix64 (host/codebook/splitmix64.hpp) and integer arithmetic only,
// no std:: distributions. Throws std::invalid_argument for out-of-range parameters or
// codebooks validate() rejects.
Model random_model(std::vector<codebook::Codebook> codebooks, const RandomModelParams& params);

// The rectangles alone, drawn from `rng` as random_model draws them (training draws its
// rectangle sets this way too; parameters are not checked here).
std::array<std::vector<box::BoxRect>, kRepresentations> random_rectangles(const RandomModelParams& params,
                                                                         codebook::SplitMix64& rng);

}  // namespace matchboost::model
