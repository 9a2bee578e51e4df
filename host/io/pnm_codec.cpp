#include "host/io/pnm_codec.hpp"

#include <opencv2/imgproc.hpp>

#include <cctype>
#include <stdexcept>

namespace matchboost::io {

namespace {

// Reads the header's whitespace-separated decimal fields, skipping '#' comments.
class HeaderReader {
 public:
  HeaderReader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  long field(const char* what) {
    skip_space_and_comments();
    long value = 0;
    std::size_t digits = 0;
    while (offset_ < bytes_.size() && std::isdigit(static_cast<unsigned char>(bytes_[offset_]))) {
      value = value * 10 + (bytes_[offset_++] - '0');
      if (value > 1'000'000) throw error(std::string(what) + " is out of range");
      ++digits;
    }
    if (digits == 0) throw error(std::string("no ") + what + " in the header");
    return value;
  }

  // The single whitespace character between the header and the samples.
  std::size_t data_offset() {
    if (offset_ >= bytes_.size() || !std::isspace(static_cast<unsigned char>(bytes_[offset_])))
      throw error("no whitespace after the maximum value");
    return offset_ + 1;
  }

  std::runtime_error error(const std::string& why) const { return std::runtime_error(name_ + ": not a readable PGM/PPM: " + why); }

 private:
  void skip_space_and_comments() {
    while (offset_ < bytes_.size()) {
      if (bytes_[offset_] == '#') {
        while (offset_ < bytes_.size() && bytes_[offset_] != '\n') ++offset_;
      } else if (std::isspace(static_cast<unsigned char>(bytes_[offset_]))) {
        ++offset_;
      } else {
        return;
      }
    }
  }

  std::string_view bytes_;
  const std::string& name_;
  std::size_t offset_ = 2;  // after the magic
};

constexpr long kMaxSide = 1 << 15;

}  // namespace

cv::Mat decode_pnm(std::string_view bytes, const std::string& name) {
  HeaderReader header(bytes, name);
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '6'))
    throw header.error("not a binary PGM (P5) or PPM (P6)");
  const int channels = bytes[1] == '6' ? 3 : 1;
  const long width = header.field("width"), height = header.field("height"), max_value = header.field("maximum value");
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
    throw header.error(std::to_string(width) + "x" + std::to_string(height) + " is not a size this reader accepts");
  if (max_value < 1 || max_value > 65535) throw header.error("maximum value " + std::to_string(max_value) + " outside 1 .. 65535");
  const std::size_t offset = header.data_offset();
  const bool wide = max_value > 255;
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(wide ? CV_16U : CV_8U, channels));
  const std::size_t row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) * (wide ? 2 : 1);
  if (bytes.size() - offset < row_bytes * static_cast<std::size_t>(height))
    throw header.error("the file ends inside the samples (" + std::to_string(bytes.size() - offset) + " bytes of " +
                       std::to_string(row_bytes * static_cast<std::size_t>(height)) + ")");
  const auto* samples = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  for (int y = 0; y < image.rows; ++y) {
    const unsigned char* in = samples + static_cast<std::size_t>(y) * row_bytes;
    if (!wide) {
      std::copy(in, in + row_bytes, image.ptr<unsigned char>(y));
      continue;
    }
    auto* out = image.ptr<unsigned short>(y);  // samples are big-endian
    for (std::size_t i = 0; i < row_bytes / 2; ++i) out[i] = static_cast<unsigned short>(in[2 * i] << 8 | in[2 * i + 1]);
  }
  if (channels == 3) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  return image;
}

}  // namespace matchboost::io
