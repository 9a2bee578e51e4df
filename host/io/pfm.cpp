#include "host/io/pfm.hpp"

#include "host/io/atomic_file.hpp"
#include "host/io/byte_order.hpp"
#include "host/io/mat_check.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace matchboost::io {
namespace {

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

// Splits the text header into its four fields; `data_start` is where the floats begin.
class PfmHeader {
 public:
  PfmHeader(const std::string& path, std::string_view file) : path_(path), file_(file) {
    if (file_.size() < 2 || file_[0] != 'P' || (file_[1] != 'f' && file_[1] != 'F'))
      throw std::runtime_error(path_ + ": not a PFM file (wrong magic: expected \"Pf\" or \"PF\")");
    channels = file_[1] == 'F' ? 3 : 1;
    at_ = 2;
    width = dimension("width");
    height = dimension("height");
    scale = number();
    if (at_ >= file_.size() || !is_space(file_[at_])) fail("no whitespace after the scale");
    data_start = at_ + 1;  // exactly one whitespace character: the data may begin with a space-like byte
    if (!std::isfinite(scale) || scale == 0.0) fail("scale must be a non-zero number (its sign gives the byte order)");
  }

  int channels = 1;
  int width = 0;
  int height = 0;
  double scale = 0.0;
  std::size_t data_start = 0;

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw std::runtime_error(path_ + ": malformed PFM header: " + problem);
  }
  std::string token(const char* what) {
    if (at_ >= file_.size() || !is_space(file_[at_])) fail(std::string("no whitespace before the ") + what);
    while (at_ < file_.size() && is_space(file_[at_])) ++at_;
    const std::size_t start = at_;
    while (at_ < file_.size() && !is_space(file_[at_]) && at_ - start < 32) ++at_;
    if (at_ == start) fail(std::string("missing ") + what);
    return std::string(file_.substr(start, at_ - start));
  }
  // std::from_chars: whole token, no locale, no exceptions.
  template <class Number>
  bool parse(const std::string& text, Number& value) {
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    return error == std::errc() && end == text.data() + text.size();
  }
  int dimension(const char* what) {
    const std::string text = token(what);
    int value = 0;
    if (!parse(text, value) || value < 1 || value > (1 << 20))
      fail(std::string(what) + " '" + text + "' is not an integer in [1, 2^20]");
    return value;
  }
  double number() {
    const std::string text = token("scale");
    double value = 0.0;
    if (!parse(text, value)) fail("scale '" + text + "' is not a number");
    return value;
  }

  const std::string& path_;
  std::string_view file_;
  std::size_t at_ = 0;
};

}  // namespace

void write_pfm(const std::string& path, const cv::Mat& image) {
  const bool colour = !image.empty() && image.type() == CV_32FC3;
  require_type(image, colour ? CV_32FC3 : CV_32FC1, path, "write_pfm");
  const std::string header = std::string(colour ? "PF" : "Pf") + "\n" + std::to_string(image.cols) + " " +
                             std::to_string(image.rows) + "\n-1\n";
  std::vector<unsigned char> bytes(header.begin(), header.end());
  const std::size_t row_values = static_cast<std::size_t>(image.cols) * static_cast<std::size_t>(image.channels());
  bytes.reserve(bytes.size() + row_values * static_cast<std::size_t>(image.rows) * 4);
  for (int y = image.rows - 1; y >= 0; --y) {
    const float* row = image.ptr<float>(y);
    for (std::size_t i = 0; i < row_values; ++i) append_f32_le(bytes, row[i]);
  }
  write_file_atomically(path, bytes);
}

cv::Mat read_pfm(const std::string& path) { return decode_pfm(read_file(path), path); }

cv::Mat decode_pfm(std::string_view file, const std::string& path) {
  const PfmHeader header(path, file);
  const std::size_t row_values = static_cast<std::size_t>(header.width) * static_cast<std::size_t>(header.channels);
  const std::size_t needed = row_values * static_cast<std::size_t>(header.height) * 4;
  const std::size_t present = file.size() - header.data_start;
  if (present != needed)
    throw std::runtime_error(path + (present < needed ? ": truncated PFM file: " : ": corrupt PFM file: ") +
                             std::to_string(header.width) + "x" + std::to_string(header.height) + "x" +
                             std::to_string(header.channels) + " floats need " + std::to_string(needed) +
                             " bytes of data, the file has " + std::to_string(present));
  const bool little_endian = header.scale < 0.0;
  cv::Mat image(header.height, header.width, header.channels == 3 ? CV_32FC3 : CV_32FC1);
  const auto* data = reinterpret_cast<const unsigned char*>(file.data()) + header.data_start;
  for (int y = 0; y < header.height; ++y) {
    const unsigned char* stored = data + static_cast<std::size_t>(header.height - 1 - y) * row_values * 4;
    float* row = image.ptr<float>(y);
    for (std::size_t i = 0; i < row_values; ++i) {
      row[i] = little_endian ? load_f32_le(stored + 4 * i) : load_f32_be(stored + 4 * i);
    }
  }
  return image;
}

}  // namespace matchboost::io
