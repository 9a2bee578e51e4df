#pragma once
// NumPy .npy files (format version 1.0) of float32 or float16, C order, any number of
// dimensions: how cost volumes and other dense arrays leave the program.
//
// Layout (numpy.lib.format): magic "\x93NUMPY", major 1, minor 0, uint16 little-endian
// header length H, then H bytes of ASCII Python dict literal, e.g.
//   {'descr': '<f4', 'fortran_order': False, 'shape': (375, 450, 64), }
// padded with spaces and ended by '\n' so that the data starts at a multiple of 64
// bytes; then the values, little-endian, last index fastest.

#include "host/io/atomic_file.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace matchboost::io {

enum class NpyDtype {
  float32,  // '<f4'
  float16,  // '<f2', IEEE-754 binary16
};

// binary32 -> binary16, rounding to nearest, ties to even. Overflow gives +-inf, values
// below half the smallest subnormal give +-0, NaN stays NaN (quiet, payload's top bits
// kept).
std::uint16_t float_to_half(float value);
// binary16 -> binary32; exact.
float half_to_float(std::uint16_t bits);

// Streams an array into `path` atomically: values are converted to `dtype` as they are
// appended, and the file only appears under `path` when commit() finds exactly
// prod(shape) values appended. Appending past prod(shape) throws std::length_error;
// commit() with fewer throws std::runtime_error and removes the temporary file.
// Destroying an uncommitted writer leaves no file.
class NpyWriter {
 public:
  NpyWriter(const std::string& path, NpyDtype dtype, std::vector<std::size_t> shape);

  void append(std::span<const float> values);
  void commit();

  std::size_t expected_count() const { return expected_; }
  std::size_t appended_count() const { return appended_; }

 private:
  void flush();

  AtomicFileWriter file_;
  NpyDtype dtype_;
  std::size_t expected_ = 1;
  std::size_t appended_ = 0;
  std::vector<unsigned char> buffer_;
};

// Writes a whole array at once with an NpyWriter.
void write_npy(const std::string& path, NpyDtype dtype, std::vector<std::size_t> shape, std::span<const float> values);

struct NpyArray {
  NpyDtype dtype = NpyDtype::float32;  // as stored; values are float either way
  std::vector<std::size_t> shape;
  std::vector<float> values;  // C order
};

// Reads a little-endian float32 or float16 C-order .npy file (versions 1.0, 2.0 and
// 3.0). Throws std::runtime_error naming `path` and the problem: not an .npy file
// (magic), unsupported version, dtype or Fortran order, malformed header, truncated or
// over-long data.
NpyArray read_npy(const std::string& path);

// read_npy on a file's bytes; errors name `source_name` where read_npy names the path.
NpyArray decode_npy(std::string_view bytes, const std::string& source_name);

}  // namespace matchboost::io
