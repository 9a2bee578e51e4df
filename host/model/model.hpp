#pragma once
// The matching classifier (paper, "Training the classifier") and its file.
//
// The classifier is a sum of M decision stumps over differences of rectangle features,
//
//   H(I1, I2, x1, x2) = sum_m h_m,
//   h = a * [ Phi^r(I1, x1)_i - Phi^r(I2, x2)_i > theta ] + b,
//
// or, for a stump marked `absolute`, the same test on |Phi^r(I1, x1)_i - Phi^r(I2, x2)_i|
// (the paper: "if the likelihood of a systematic error is the same for both images, we
// can alternatively use the absolute difference"; one such stump bounds a difference on
// both sides, which takes two signed ones),
//
// where Phi^r(I, x)_i is the MEAN of channel i of one representation (Representation in
// host/stack/representation_stack.hpp) over rectangle r placed at x:
//
//  * bags of words (texton_words .. selfsim_words): r is in cells of the bag-of-words
//    grid (`cell` x `cell` pixels), relative to the cell holding x; channel i is visual
//    word i of that representation's codebook. A pixel's soft weights over its nearest
//    words sum to 1, a cell's value for word i is the sum of its pixels' weights for i
//    (so 1.0 = one whole pixel's vote), and Phi^r is the mean of that over r's cells:
//    word occurrences per cell. (The integral images hold the weights in fixed point,
//    kWeightOne = 256 for 1; converting theta to those units is the evaluator's job.)
//  * texton_mean: r is in pixels, relative to x; channel i < 17 is texton response i,
//    channels from 17 on the model's fine channels (Model::fine, host/features/
//    fine_channels.hpp), and Phi^r is the channel's mean over r's pixels, in its own
//    units (CIELab and filter responses on it; 0 or 1 for a census bit).
//
// theta is a real threshold in those units. a and b are fixed point, kStumpOne = 1.0,
// so that H is accumulated exactly in int32 on every device (see validate()). How the
// two rectangles are cropped at the image edges is the evaluator's rule
// (shaders/include/stump.inc), not the model's.

#include "host/codebook/codebook.hpp"
#include "host/features/fine_channels.hpp"
#include "host/stack/representation_stack.hpp"
#include "kernels_ref/box_sum.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace matchboost::model {

inline constexpr std::int32_t kStumpOne = 65536;  // fixed-point 1.0 of a stump's a and b

struct Stump {
  Representation representation = Representation::texton_mean;
  std::uint32_t rectangle = 0;  // index into Model::rectangles[representation]
  std::uint32_t channel = 0;    // visual word (< the codebook's words) or texton response (< 17)
  float theta = 0.0f;           // threshold on the difference of means, real units (see above)
  std::int32_t a = 0;           // added when the test holds, fixed point (kStumpOne = 1.0)
  std::int32_t b = 0;           // always added, fixed point
  bool absolute = false;        // test |Phi1 - Phi2| > theta instead of Phi1 - Phi2 > theta
};

struct Model {
  // The four bag-of-words vocabularies, named "texton", "sift", "ltp", "selfsim"
  // (kBagDescriptorNames), in any order; each fixes its representation's channel count.
  std::vector<codebook::Codebook> codebooks;
  int cell = 4;  // bag-of-words cell size in pixels
  // Per representation (indexed by Representation), the rectangles the stumps read:
  // half-open, relative to the pixel's cell (bags of words, in cells) or to the pixel
  // (texton_mean, in pixels); not necessarily centred on it.
  std::array<std::vector<box::BoxRect>, kRepresentations> rectangles;
  std::vector<Stump> stumps;
  // Fine channels appended to the average features (none in models before version 3).
  features::FineChannelParams fine;
  std::string training_config;  // free-form JSON text describing how it was trained (may be empty)
};

// Largest |coordinate| of a rectangle corner: keeps positions plus offsets and areas far
// from int32 overflow in every evaluator.
inline constexpr int kMaxRectangleCoordinate = 1 << 15;

// The codebook of a bag-of-words representation, found by its descriptor name; throws
// std::invalid_argument if the model has none (or for texton_mean).
const codebook::Codebook& bag_codebook(const Model& model, Representation bag);

// Number of channels of a representation: the codebook's words for a bag of words,
// features::kTextonDims (17) plus the fine channels for texton_mean. Throws like
// bag_codebook.
std::uint32_t channel_count(const Model& model, Representation r);

// Checks everything the evaluators rely on; throws std::invalid_argument naming the
// first problem:
//  * codebooks: exactly the four names of kBagDescriptorNames, once each, each with at
//    least one word, words * dims centre values, and whatever else save_codebooks
//    requires (finite centres, a positive sigma, 0 or dims positive dimension scales);
//  * cell >= 1;
//  * fine channels that features::check_fine_channels accepts;
//  * every rectangle non-empty (x0 < x1, y0 < y1), corners within ±kMaxRectangleCoordinate;
//  * every stump: a representation 0..4, a rectangle index below that representation's
//    rectangle count, a channel below its channel count, a finite theta, and a + b
//    representable in int32;
//  * the sum over all stumps of |a| + |b| below 2^31. Any partial sum of H, whichever
//    stumps fire and in whatever order they are accumulated, is a sum of a subset of
//    the a's and b's, so its magnitude is at most that total: accumulating H in int32
//    can never overflow.
void validate(const Model& model);

// Model file, version 3 (versions 1 and 2 are still read; a model without fine channels
// is written as version 2, which has no fine-channel fields; version 1 has no difference
// field and only signed stumps). All integers little-endian (signed ones two's complement),
// floats IEEE-754 binary32 little-endian, whatever the host's byte order.
//
//   offset  size  field
//   0       8     magic "MBMODEL\0"
//   8       4     format version (2), uint32
//   12      8     payload size P in bytes (everything between this header and the checksum), uint64
//   20      P     payload:
//                   8          codebook blob length B, uint64
//                   B          the codebooks, exactly as a codebook file (codebook.hpp, with its own
//                              header and checksum; encode_codebooks / decode_codebooks)
//                   4          cell, int32 (>= 1)
//                   12         version 3 only: fine channels, uint32 each: Lab (0 or 1), census width,
//                              census height (0 x 0: no census bits)
//                   5 times, for texton_words, sift_words, ltp_words, selfsim_words, texton_mean:
//                     4        rectangle count R, uint32
//                     16 * R   rectangles: x0, y0, x1, y1, int32 each
//                   4          stump count S, uint32
//                   28 * S     stumps: representation uint32, rectangle uint32, channel uint32,
//                              theta float32, a int32, b int32, difference uint32 (0 signed,
//                              1 absolute; version 1: 24 bytes, no difference field)
//                   4          training_config length T, uint32
//                   T          training_config, UTF-8, no terminator
//   20 + P  8     FNV-1a-64 (codebook::fnv1a64) of bytes [0, 20 + P): header and payload
//
// Every count is checked against the bytes left before anything is allocated for it,
// and the decoded model must pass validate().
inline constexpr char kModelMagic[8] = {'M', 'B', 'M', 'O', 'D', 'E', 'L', '\0'};
inline constexpr std::uint32_t kModelFormatVersion = 3;
inline constexpr std::uint32_t kOldestModelFormatVersion = 1;

// The file's bytes; validates first (std::invalid_argument).
std::vector<unsigned char> encode_model(const Model& model);
// Parses a model file's bytes; throws std::runtime_error "<source_name>: <problem>" for
// anything but a valid model (truncated, wrong magic, unsupported version, checksum
// mismatch, inconsistent sizes, a model that fails validate()).
Model decode_model(std::span<const unsigned char> bytes, const std::string& source_name);

// Validates (std::invalid_argument, before any file exists), then writes the file
// atomically (io::write_file_atomically: temporary file, fsync, rename): `path` only
// ever names a complete file. Throws std::runtime_error naming `path` when it cannot be
// written, leaving no temporary file behind.
void save_model(const std::string& path, const Model& model);

// Reads a file written by save_model; throws std::runtime_error naming `path` and the
// problem (as decode_model, or cannot open / not a regular file).
Model load_model(const std::string& path);

// 16 lowercase hex digits of the FNV-1a-64 of encode_model(model): the same model gives
// the same hash on every platform. Validates like encode_model.
std::string model_hash(const Model& model);

}  // namespace matchboost::model
