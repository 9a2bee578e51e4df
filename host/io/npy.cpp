#include "host/io/npy.hpp"

#include "host/io/byte_order.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>

namespace matchboost::io {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicBytes = 6;
constexpr std::size_t kAlignment = 64;
constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

std::size_t item_bytes(NpyDtype dtype) { return dtype == NpyDtype::float32 ? 4 : 2; }
const char* descr(NpyDtype dtype) { return dtype == NpyDtype::float32 ? "<f4" : "<f2"; }

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";  // a Python 1-tuple
  return text + ")";
}

// prod(shape), or nullopt if it does not fit in size_t.
std::optional<std::size_t> element_count(const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (const std::size_t extent : shape) {
    if (extent != 0 && count > std::numeric_limits<std::size_t>::max() / extent) return std::nullopt;
    count *= extent;
  }
  return count;
}

std::vector<unsigned char> header_bytes(NpyDtype dtype, const std::vector<std::size_t>& shape, const std::string& path) {
  std::string dict = std::string("{'descr': '") + descr(dtype) + "', 'fortran_order': False, 'shape': " +
                     shape_text(shape) + ", }";
  const std::size_t preamble = kMagicBytes + 2 + 2;  // magic, version, header length
  const std::size_t unpadded = preamble + dict.size() + 1;  // + '\n'
  const std::size_t total = (unpadded + kAlignment - 1) / kAlignment * kAlignment;
  const std::size_t header_length = total - preamble;
  if (header_length > std::numeric_limits<std::uint16_t>::max())
    throw std::invalid_argument(path + ": .npy header of " + std::to_string(header_length) +
                                " bytes does not fit format version 1.0 (too many dimensions)");
  dict.append(total - unpadded, ' ');
  dict += '\n';
  std::vector<unsigned char> bytes(kMagic, kMagic + kMagicBytes);
  bytes.push_back(1);  // major version
  bytes.push_back(0);  // minor version
  bytes.push_back(static_cast<unsigned char>(header_length & 0xFF));
  bytes.push_back(static_cast<unsigned char>(header_length >> 8));
  bytes.insert(bytes.end(), dict.begin(), dict.end());
  return bytes;
}

// ---- header dict parsing: the literal numpy writes, with any spacing or key order ----

struct NpyHeader {
  std::string descr;
  std::optional<bool> fortran_order;
  std::optional<std::vector<std::size_t>> shape;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& path, std::string_view text) : path_(path), text_(text) {}

  NpyHeader parse() {
    NpyHeader header;
    bool has_descr = false;
    expect('{');
    while (!accept('}')) {
      const std::string key = quoted_string();
      expect(':');
      if (key == "descr") {
        header.descr = quoted_string();
        has_descr = true;
      } else if (key == "fortran_order") {
        header.fortran_order = boolean();
      } else if (key == "shape") {
        header.shape = tuple();
      } else {
        fail("unknown key '" + key + "'");
      }
      if (!accept(',')) {
        expect('}');
        break;
      }
    }
    skip_space();
    if (at_ < text_.size()) fail("unexpected text after the dict");
    if (!has_descr || !header.fortran_order || !header.shape) fail("the dict lacks 'descr', 'fortran_order' or 'shape'");
    return header;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw std::runtime_error(path_ + ": malformed .npy header: " + problem + " in " + std::string(text_.substr(0, 200)));
  }
  void skip_space() {
    while (at_ < text_.size() && (text_[at_] == ' ' || text_[at_] == '\n' || text_[at_] == '\t')) ++at_;
  }
  bool accept(char c) {
    skip_space();
    if (at_ < text_.size() && text_[at_] == c) {
      ++at_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!accept(c)) fail(std::string("expected '") + c + "'");
  }
  std::string quoted_string() {
    skip_space();
    if (at_ >= text_.size() || (text_[at_] != '\'' && text_[at_] != '"')) fail("expected a quoted string");
    const char quote = text_[at_++];
    const std::size_t end = text_.find(quote, at_);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string value(text_.substr(at_, end - at_));
    at_ = end + 1;
    return value;
  }
  bool boolean() {
    skip_space();
    for (const auto& [word, value] : {std::pair{std::string_view("True"), true}, std::pair{std::string_view("False"), false}})
      if (text_.substr(at_, word.size()) == word) {
        at_ += word.size();
        return value;
      }
    fail("expected True or False");
  }
  std::vector<std::size_t> tuple() {
    std::vector<std::size_t> values;
    expect('(');
    while (!accept(')')) {
      skip_space();
      const std::size_t start = at_;
      std::size_t value = 0;
      while (at_ < text_.size() && text_[at_] >= '0' && text_[at_] <= '9') {
        const auto digit = static_cast<std::size_t>(text_[at_] - '0');
        if (value > (std::numeric_limits<std::size_t>::max() - digit) / 10) fail("shape extent too large");
        value = value * 10 + digit;
        ++at_;
      }
      if (at_ == start) fail("expected a non-negative integer in the shape");
      values.push_back(value);
      if (!accept(',')) {
        expect(')');
        break;
      }
    }
    return values;
  }

  const std::string& path_;
  std::string_view text_;
  std::size_t at_ = 0;
};

}  // namespace

std::uint16_t float_to_half(float value) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t exponent = (bits >> 23) & 0xFFu;
  const std::uint32_t mantissa = bits & 0x7FFFFFu;
  if (exponent == 0xFF) {
    if (mantissa == 0) return static_cast<std::uint16_t>(sign | 0x7C00u);
    // Quiet bit set, so a payload whose kept bits are all zero still reads as NaN.
    return static_cast<std::uint16_t>(sign | 0x7E00u | (mantissa >> 13));
  }
  const int e = static_cast<int>(exponent) - 127;
  if (e > 15) return static_cast<std::uint16_t>(sign | 0x7C00u);

  // Both branches round `kept + dropped / 2^shift` to nearest, ties to even; a carry out
  // of the mantissa moves into the exponent, which is the correctly rounded result (up
  // to and including infinity).
  std::uint32_t kept = 0;
  std::uint32_t dropped = 0;
  int shift = 0;
  if (e >= -14) {
    shift = 13;
    kept = (static_cast<std::uint32_t>(e + 15) << 10) | (mantissa >> 13);
    dropped = mantissa & 0x1FFFu;
  } else {
    // Half subnormal: the value in units of 2^-24 is (1.mantissa) * 2^(e + 24), i.e. the
    // 24-bit significand shifted right by -(e + 1). Float subnormals (e = -127) and
    // anything below 2^-25 round to zero.
    shift = -(e + 1);
    if (shift > 24) return sign;
    const std::uint32_t significand = mantissa | 0x800000u;
    kept = significand >> shift;
    dropped = significand & ((1u << shift) - 1u);
  }
  const std::uint32_t halfway = 1u << (shift - 1);
  if (dropped > halfway || (dropped == halfway && (kept & 1u) != 0)) ++kept;
  return static_cast<std::uint16_t>(sign | kept);
}

float half_to_float(std::uint16_t half) {
  const std::uint32_t sign = static_cast<std::uint32_t>(half & 0x8000u) << 16;
  const std::uint32_t exponent = (half >> 10) & 0x1Fu;
  const std::uint32_t mantissa = half & 0x3FFu;
  if (exponent == 0) {
    const float magnitude = std::ldexp(static_cast<float>(mantissa), -24);  // zero or subnormal, exact
    return sign != 0 ? -magnitude : magnitude;
  }
  if (exponent == 0x1F) return std::bit_cast<float>(sign | 0x7F800000u | (mantissa << 13));
  return std::bit_cast<float>(sign | ((exponent - 15 + 127) << 23) | (mantissa << 13));
}

NpyWriter::NpyWriter(const std::string& path, NpyDtype dtype, std::vector<std::size_t> shape)
    : file_(path), dtype_(dtype) {
  const auto count = element_count(shape);
  if (!count) throw std::invalid_argument(path + ": .npy shape " + shape_text(shape) + " has too many elements");
  expected_ = *count;
  buffer_ = header_bytes(dtype, shape, path);
}

void NpyWriter::append(std::span<const float> values) {
  if (values.size() > expected_ - appended_)
    throw std::length_error(file_.path() + ": appending " + std::to_string(values.size()) + " values to an .npy array of " +
                            std::to_string(expected_) + " that already has " + std::to_string(appended_));
  for (const float v : values) {
    const std::uint32_t bits = dtype_ == NpyDtype::float32 ? std::bit_cast<std::uint32_t>(v) : float_to_half(v);
    append_le(buffer_, bits, item_bytes(dtype_));
    if (buffer_.size() >= kFlushBytes) flush();
  }
  appended_ += values.size();
}

void NpyWriter::flush() {
  file_.write(buffer_);
  buffer_.clear();
}

void NpyWriter::commit() {
  if (appended_ != expected_) {
    file_.abandon();
    throw std::runtime_error(file_.path() + ": .npy array has " + std::to_string(appended_) + " of its " +
                             std::to_string(expected_) + " values; nothing written");
  }
  flush();
  file_.commit();
}

void write_npy(const std::string& path, NpyDtype dtype, std::vector<std::size_t> shape, std::span<const float> values) {
  NpyWriter writer(path, dtype, std::move(shape));
  writer.append(values);
  writer.commit();
}

NpyArray read_npy(const std::string& path) { return decode_npy(read_file(path), path); }

NpyArray decode_npy(std::string_view file, const std::string& path) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(file.data());
  if (file.size() < kMagicBytes || std::memcmp(file.data(), kMagic, kMagicBytes) != 0)
    throw std::runtime_error(path + ": not an .npy file (wrong magic)");
  if (file.size() < kMagicBytes + 2) throw std::runtime_error(path + ": truncated .npy file: no version");
  const unsigned major = bytes[6];
  const unsigned minor = bytes[7];
  if (major < 1 || major > 3 || minor != 0)
    throw std::runtime_error(path + ": unsupported .npy format version " + std::to_string(major) + "." +
                             std::to_string(minor) + " (this reader knows 1.0, 2.0 and 3.0)");
  const std::size_t length_bytes = major == 1 ? 2 : 4;
  const std::size_t preamble = kMagicBytes + 2 + length_bytes;
  if (file.size() < preamble) throw std::runtime_error(path + ": truncated .npy file: no header length");
  const std::size_t header_length = load_le(bytes + kMagicBytes + 2, length_bytes);
  if (header_length > file.size() - preamble)
    throw std::runtime_error(path + ": truncated .npy file: " + std::to_string(file.size()) + " bytes, but the header alone needs " +
                             std::to_string(preamble + header_length));
  const NpyHeader header = HeaderParser(path, std::string_view(file).substr(preamble, header_length)).parse();

  NpyArray array;
  if (header.descr == "<f4") {
    array.dtype = NpyDtype::float32;
  } else if (header.descr == "<f2") {
    array.dtype = NpyDtype::float16;
  } else {
    throw std::runtime_error(path + ": unsupported .npy dtype '" + header.descr +
                             "' (this reader takes little-endian float32 '<f4' and float16 '<f2')");
  }
  if (*header.fortran_order)
    throw std::runtime_error(path + ": Fortran-order .npy arrays are not supported (C order only)");
  array.shape = *header.shape;

  const auto count = element_count(array.shape);
  const std::size_t item = item_bytes(array.dtype);
  if (!count || *count > std::numeric_limits<std::size_t>::max() / item)
    throw std::runtime_error(path + ": corrupt .npy file: shape " + shape_text(array.shape) + " has too many elements");
  const std::size_t needed = *count * item;
  const std::size_t present = file.size() - preamble - header_length;
  if (needed != present)
    throw std::runtime_error(path + (needed > present ? ": truncated .npy file: " : ": corrupt .npy file: ") + "shape " +
                             shape_text(array.shape) + " needs " + std::to_string(needed) + " bytes of data, the file has " +
                             std::to_string(present));
  array.values.resize(*count);
  const unsigned char* data = bytes + preamble + header_length;
  for (std::size_t i = 0; i < *count; ++i) {
    const std::uint32_t bits = load_le(data + i * item, item);
    array.values[i] = array.dtype == NpyDtype::float32 ? std::bit_cast<float>(bits)
                                                       : half_to_float(static_cast<std::uint16_t>(bits));
  }
  return array;
}

}  // namespace matchboost::io
