#pragma once
// PNG encoding and decoding through libpng, in OpenCV's channel order (B, G, R, A) and
// the host's byte order, so the rest of matchboost sees the cv::Mat it always has.

#include <opencv2/core.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace matchboost::io {

// The PNG in `bytes` unchanged in depth (8 or 16 bit): grey as 1 channel, colour as BGR,
// grey + alpha and colour + alpha (or a tRNS chunk) as BGRA; palettes expanded, bit
// depths below 8 scaled up to 8. std::runtime_error "<name>: not a readable PNG: <why>".
cv::Mat decode_png(std::string_view bytes, const std::string& name);

// `image` (CV_8U or CV_16U with 1, 2, 3 or 4 channels, colour in B, G, R order) as PNG
// bytes; std::runtime_error naming `name` for any other type.
std::vector<unsigned char> encode_png(const cv::Mat& image, const std::string& name);

}  // namespace matchboost::io
