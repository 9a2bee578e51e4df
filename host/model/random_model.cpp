#include "host/model/random_model.hpp"

#include "host/features/texton.hpp"
#include "util/splitmix64.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace matchboost::model {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("random_model: " + what);
}

// Uniform integer in [lo, hi], lo <= hi (SplitMix64::below rejects, so no modulo bias).
std::int64_t uniform_int(codebook::SplitMix64& rng, std::int64_t lo, std::int64_t hi) {
  const auto span = static_cast<std::uint64_t>(hi - lo) + 1u;
  return lo + static_cast<std::int64_t>(rng.below(span));
}

// Uniform in [-half_width, half_width): unit() is an exact multiple of 2^-53, so the
// double is exact and its rounding to float is IEEE round-to-nearest on every platform.
float uniform_symmetric(codebook::SplitMix64& rng, double half_width) {
  return static_cast<float>((2.0 * rng.unit() - 1.0) * half_width);
}

// Centred placement: the low edge of a side `size` long centred on `centre`. An odd
// side is centred exactly; an even side's centre falls half a unit left or right of
// it, whichever the coin says, so neither side is favoured.
int centred_low_edge(codebook::SplitMix64& rng, int centre, int size) {
  const int below_centre = size % 2 == 1 ? size / 2 : size / 2 - static_cast<int>(rng.below(2));
  return centre - below_centre;
}

// A side in [1, max_size] as RandomModelParams::Sizes says. Octaves: an octave
// [2^k, 2^(k+1)) that starts at or below max_size, uniformly, then a side uniform in it
// (clipped to max_size): integers only, so the same on every platform.
int random_side(codebook::SplitMix64& rng, RandomModelParams::Sizes sizes, int max_size) {
  if (sizes == RandomModelParams::Sizes::uniform) return static_cast<int>(uniform_int(rng, 1, max_size));
  int octaves = 1;
  while ((2 << (octaves - 1)) <= max_size) ++octaves;  // octave k starts at 2^k
  const int k = static_cast<int>(rng.below(static_cast<std::uint64_t>(octaves)));
  const int lo = 1 << k;
  return static_cast<int>(uniform_int(rng, lo, std::min(2 * lo - 1, max_size)));
}

// Draw order (offsets, then sizes, then the centred coins) keeps the corner placement's
// uniform rectangles those of models trained before the other draws existed. A rectangle
// at the pixel draws no offsets: its centre is the pixel, whatever the placement.
box::BoxRect random_rect(codebook::SplitMix64& rng, const RandomModelParams& p, int max_offset, int max_size,
                         bool at_pixel) {
  const int offset_x = at_pixel ? 0 : static_cast<int>(uniform_int(rng, -max_offset, max_offset));
  const int offset_y = at_pixel ? 0 : static_cast<int>(uniform_int(rng, -max_offset, max_offset));
  const int size_x = random_side(rng, p.sizes, max_size);
  const int size_y = random_side(rng, p.sizes, max_size);
  const bool corner = !at_pixel && p.placement == RandomModelParams::Placement::corner;
  box::BoxRect r{};
  r.x0 = corner ? offset_x : centred_low_edge(rng, offset_x, size_x);
  r.y0 = corner ? offset_y : centred_low_edge(rng, offset_y, size_y);
  r.x1 = r.x0 + size_x;
  r.y1 = r.y0 + size_y;
  return r;
}

}  // namespace

std::array<std::vector<box::BoxRect>, kRepresentations> random_rectangles(const RandomModelParams& p,
                                                                         codebook::SplitMix64& rng) {
  std::array<std::vector<box::BoxRect>, kRepresentations> out;
  for (int r = 0; r < kRepresentations; ++r) {
    const bool bag = r < kBagsOfWords;
    auto& rects = out[static_cast<std::size_t>(r)];
    rects.reserve(static_cast<std::size_t>(p.rectangles_per_representation));
    for (int k = 0; k < p.rectangles_per_representation; ++k) {
      // No coin when no rectangle is at the pixel: the draws of earlier models stay.
      const bool at_pixel = p.pixel_share > 0.0 && rng.unit() < p.pixel_share;
      rects.push_back(random_rect(rng, p, bag ? p.max_offset_cells : p.max_offset_pixels,
                                  bag ? p.max_size_cells : p.max_size_pixels, at_pixel));
    }
  }
  return out;
}

Model random_model(std::vector<codebook::Codebook> codebooks, const RandomModelParams& p) {
  require(p.stumps >= 0, "stumps " + std::to_string(p.stumps) + " is negative");
  require(p.rectangles_per_representation >= 1, "rectangles_per_representation must be at least 1");
  require(p.max_offset_cells >= 0 && p.max_offset_pixels >= 0, "max offsets must not be negative");
  require(p.max_size_cells >= 1 && p.max_size_pixels >= 1, "max sizes must be at least 1");
  require(p.absolute_fraction >= 0.0 && p.absolute_fraction <= 1.0, "absolute_fraction must lie in [0, 1]");
  require(p.pixel_share >= 0.0 && p.pixel_share <= 1.0, "pixel_share must lie in [0, 1]");
  // Corners must stay within validate()'s bound.
  require(p.max_offset_cells <= kMaxRectangleCoordinate / 2 && p.max_size_cells <= kMaxRectangleCoordinate / 2 &&
              p.max_offset_pixels <= kMaxRectangleCoordinate / 2 && p.max_size_pixels <= kMaxRectangleCoordinate / 2,
          "max offsets and sizes must be at most " + std::to_string(kMaxRectangleCoordinate / 2));

  Model model;
  model.codebooks = std::move(codebooks);
  model.cell = 4;
  model.fine = p.fine;
  validate(model);  // the codebooks and fine channels, before their channel counts are used

  codebook::SplitMix64 rng(p.seed);
  model.rectangles = random_rectangles(p, rng);

  std::array<std::uint32_t, kRepresentations> channels{};
  for (int r = 0; r < kRepresentations; ++r)
    channels[static_cast<std::size_t>(r)] = channel_count(model, static_cast<Representation>(r));
  // |a|, |b| <= bound for every stump, so the sum of |a| + |b| <= 2 * stumps * bound <= 2^31 - 1.
  std::int64_t bound = kStumpOne;
  if (p.stumps > 0) {
    const std::int64_t fit = ((std::int64_t{1} << 31) - 1) / (2 * std::int64_t{p.stumps});
    if (fit < bound) bound = fit;
  }
  model.stumps.reserve(static_cast<std::size_t>(p.stumps));
  for (int m = 0; m < p.stumps; ++m) {
    Stump s;
    const auto r = static_cast<std::size_t>(uniform_int(rng, 0, kRepresentations - 1));
    s.representation = static_cast<Representation>(r);
    s.rectangle = static_cast<std::uint32_t>(rng.below(model.rectangles[r].size()));
    s.channel = static_cast<std::uint32_t>(rng.below(channels[r]));
    // Fine channels (after the texton responses) differ by a census bit's 1 or a few Lab units.
    const bool fine = r == kBagsOfWords && s.channel >= features::kTextonDims;
    s.theta = uniform_symmetric(rng, r < kBagsOfWords ? 0.5 : fine ? 1.0 : 10.0);
    s.a = static_cast<std::int32_t>(uniform_int(rng, -bound, bound));
    s.b = static_cast<std::int32_t>(uniform_int(rng, -bound, bound));
    s.absolute = rng.unit() < p.absolute_fraction;
    if (s.absolute) s.theta = std::fabs(s.theta);  // a negative threshold on |difference| always holds
    model.stumps.push_back(s);
  }

  model.training_config = "{\"generator\": \"random_model\", \"seed\": " + std::to_string(p.seed) +
                          ", \"stumps\": " + std::to_string(p.stumps) +
                          ", \"rectangles_per_representation\": " + std::to_string(p.rectangles_per_representation) +
                          ", \"max_offset_cells\": " + std::to_string(p.max_offset_cells) +
                          ", \"max_size_cells\": " + std::to_string(p.max_size_cells) +
                          ", \"max_offset_pixels\": " + std::to_string(p.max_offset_pixels) +
                          ", \"max_size_pixels\": " + std::to_string(p.max_size_pixels) +
                          ", \"absolute_fraction\": " + std::to_string(p.absolute_fraction) +
                          // Only when not the original draw, so older configurations keep their text.
                          (p.placement == RandomModelParams::Placement::centred ? ", \"rect_placement\": \"centred\"" : "") +
                          (p.sizes == RandomModelParams::Sizes::octaves ? ", \"rect_sizes\": \"octaves\"" : "") +
                          (p.pixel_share > 0.0 ? ", \"pixel_share\": " + std::to_string(p.pixel_share) : std::string()) +
                          (p.fine.count() > 0 ? ", \"fine_channels\": \"" + features::fine_channels_text(p.fine) + "\"" : std::string()) +
                          "}";
  validate(model);
  return model;
}

}  // namespace matchboost::model
