#include "host/io/flo.hpp"

#include "host/io/atomic_file.hpp"
#include "host/io/byte_order.hpp"
#include "host/io/mat_check.hpp"

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace matchboost::io {
namespace {

constexpr std::size_t kHeaderBytes = 12;

}  // namespace

void write_flo(const std::string& path, const cv::Mat& flow) {
  require_type(flow, CV_32FC2, path, "write_flo");
  std::vector<unsigned char> bytes;
  bytes.reserve(kHeaderBytes + flow.total() * 8);
  append_f32_le(bytes, kFloMagic);
  append_le(bytes, static_cast<std::uint32_t>(flow.cols), 4);
  append_le(bytes, static_cast<std::uint32_t>(flow.rows), 4);
  for (int y = 0; y < flow.rows; ++y) {
    const float* row = flow.ptr<float>(y);
    for (std::size_t i = 0; i < static_cast<std::size_t>(flow.cols) * 2; ++i) append_f32_le(bytes, row[i]);
  }
  write_file_atomically(path, bytes);
}

cv::Mat read_flo(const std::string& path) { return decode_flo(read_file(path), path); }

cv::Mat decode_flo(std::string_view file, const std::string& path) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(file.data());
  if (file.size() < 4 || load_f32_le(bytes) != kFloMagic)
    throw std::runtime_error(path + ": not a .flo file (wrong magic: expected float32 202021.25, \"PIEH\")");
  if (file.size() < kHeaderBytes)
    throw std::runtime_error(path + ": truncated .flo file: " + std::to_string(file.size()) +
                             " bytes, shorter than the 12-byte header");
  const auto width = std::bit_cast<std::int32_t>(load_le(bytes + 4, 4));
  const auto height = std::bit_cast<std::int32_t>(load_le(bytes + 8, 4));
  if (width < 1 || height < 1 || width > (1 << 20) || height > (1 << 20))
    throw std::runtime_error(path + ": corrupt .flo file: size " + std::to_string(width) + "x" + std::to_string(height) +
                             " is not in [1, 2^20]");
  const std::size_t values = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 2;
  const std::size_t present = file.size() - kHeaderBytes;
  if (present != values * 4)
    throw std::runtime_error(path + (present < values * 4 ? ": truncated .flo file: " : ": corrupt .flo file: ") +
                             std::to_string(width) + "x" + std::to_string(height) + " flow needs " +
                             std::to_string(values * 4) + " bytes of data, the file has " + std::to_string(present));
  cv::Mat flow(height, width, CV_32FC2);
  const unsigned char* data = bytes + kHeaderBytes;
  for (int y = 0; y < height; ++y) {
    float* row = flow.ptr<float>(y);
    const unsigned char* stored = data + static_cast<std::size_t>(y) * static_cast<std::size_t>(width) * 8;
    for (std::size_t i = 0; i < static_cast<std::size_t>(width) * 2; ++i) row[i] = load_f32_le(stored + 4 * i);
  }
  return flow;
}

}  // namespace matchboost::io
