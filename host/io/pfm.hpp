#pragma once
// Portable Float Map (.pfm): the float image format of the FlyingThings3D / SceneFlow
// disparities and of many stereo tools.
//
// Layout: "Pf" (1 channel) or "PF" (3 channels), whitespace, width, whitespace, height,
// whitespace, a scale whose sign gives the byte order (negative: little-endian), one
// whitespace character, then width * height * channels float32, rows stored from the
// bottom of the image to the top, channels interleaved.

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

namespace matchboost::io {

// Writes a CV_32FC1 image as "Pf" or a CV_32FC3 image as "PF" (channels in Mat order),
// little-endian (scale -1), atomically. Throws std::invalid_argument for any other
// type, std::runtime_error naming `path` when the file cannot be written.
void write_pfm(const std::string& path, const cv::Mat& image);

// Reads "Pf" as CV_32FC1 and "PF" as CV_32FC3 (channels in file order, i.e. as the
// writer stored them, not swapped to BGR), either byte order, top row first. The
// scale's magnitude is not applied: values are returned as stored. Throws
// std::runtime_error naming `path` for a wrong magic, a malformed header, or data
// shorter or longer than the header announces.
cv::Mat read_pfm(const std::string& path);

// read_pfm on a file's bytes; errors name `source_name` where read_pfm names the path.
cv::Mat decode_pfm(std::string_view bytes, const std::string& source_name);

}  // namespace matchboost::io
