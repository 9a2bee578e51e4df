#pragma once
// JPEG decoding through libjpeg(-turbo), in OpenCV's channel order.

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

namespace matchboost::io {

// The JPEG in `bytes`: grey as CV_8UC1, colour as CV_8UC3 B, G, R. A file libjpeg
// would decode only with a "corrupt data" warning (truncated, damaged entropy data) is
// refused, not returned with grey blocks: std::runtime_error "<name>: not a readable
// JPEG: <why>".
cv::Mat decode_jpeg(std::string_view bytes, const std::string& name);

}  // namespace matchboost::io
