#include "host/io/image_file.hpp"

#include "host/io/atomic_file.hpp"
#include "host/io/jpeg_codec.hpp"
#include "host/io/png_codec.hpp"
#include "host/io/pnm_codec.hpp"

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <stdexcept>

namespace matchboost::io {

cv::Mat decode_image(std::string_view bytes, const std::string& name) {
  if (bytes.starts_with("\x89PNG\r\n\x1a\n")) return decode_png(bytes, name);
  if (bytes.starts_with("\xff\xd8\xff")) return decode_jpeg(bytes, name);
  if (bytes.starts_with("P5") || bytes.starts_with("P6")) return decode_pnm(bytes, name);
  throw std::runtime_error(name + ": not a readable image (PNG, JPEG and binary PGM/PPM are read; this is " +
                           (bytes.empty() ? std::string("an empty file") : "none of them") + ")");
}

cv::Mat read_image_unchanged(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw std::runtime_error(path + ": no such file");
  return decode_image(read_file(path), path);
}

cv::Mat read_colour(const std::string& path) {
  cv::Mat image = read_image_unchanged(path);
  if (image.depth() == CV_16U) image.convertTo(image, CV_8U, 1.0 / 257.0);
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  return image;
}

void write_png(const std::string& path, const cv::Mat& image) { write_file_atomically(path, encode_png(image, path)); }

}  // namespace matchboost::io
