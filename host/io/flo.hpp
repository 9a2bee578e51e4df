#pragma once
// Middlebury optical flow files (.flo; Baker et al. 2011), also used by MPI-Sintel and
// FlyingChairs.
//
// Layout, little-endian: float32 magic 202021.25 (the bytes "PIEH"), int32 width,
// int32 height, then width * height (u, v) float32 pairs, row-major, top row first.

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

namespace matchboost::io {

inline constexpr float kFloMagic = 202021.25f;
// Middlebury marks a pixel's flow as unknown by components above this magnitude.
inline constexpr float kFloUnknownAbove = 1e9f;

// Writes a CV_32FC2 (u, v) flow field atomically; values are written as they are.
void write_flo(const std::string& path, const cv::Mat& flow);

// Reads a .flo file as CV_32FC2 (u, v). Values are returned as stored: unknown pixels
// keep their > kFloUnknownAbove components (they are not turned into NaN), so callers
// decide how to treat them. Throws std::runtime_error naming `path` for a wrong magic,
// a non-positive size, or a file length that does not match the size.
cv::Mat read_flo(const std::string& path);

// read_flo on a file's bytes; errors name `source_name` where read_flo names the path.
cv::Mat decode_flo(std::string_view bytes, const std::string& source_name);

}  // namespace matchboost::io
