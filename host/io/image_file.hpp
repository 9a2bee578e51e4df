#pragma once
// Image files: PNG (libpng), JPEG (libjpeg-turbo), binary PGM/PPM. Reads go through
// memory so a missing file reports the OS error; writes go through write_file_atomically.
// Channels are in OpenCV's order (B, G, R, A) throughout.

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

namespace matchboost::io {

// The image in `bytes`, by its signature, unchanged in depth and channels (png_codec.hpp,
// jpeg_codec.hpp, pnm_codec.hpp say what each gives); std::runtime_error naming `name`
// for any other content.
cv::Mat decode_image(std::string_view bytes, const std::string& name);

// The image file at `path` unchanged; std::runtime_error naming `path` if it cannot be
// read or decoded.
cv::Mat read_image_unchanged(const std::string& path);

// The image file at `path` as 8-bit BGR: grey expanded, alpha dropped, 16 bit scaled
// down (v / 257, rounded); std::runtime_error naming `path` otherwise.
cv::Mat read_colour(const std::string& path);

// Encodes `image` as PNG and writes it atomically; std::runtime_error naming `path` if it
// has a type PNG cannot hold.
void write_png(const std::string& path, const cv::Mat& image);

}  // namespace matchboost::io
