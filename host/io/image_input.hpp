#pragma once
// Reading input images (the commands, batch runs).

#include <opencv2/core.hpp>

#include <string>

namespace matchboost::io {

// The image at `path` as 8-bit BGR; std::runtime_error "<path>: no such file" or
// "<path>: not a readable image".
cv::Mat read_colour(const std::string& path);

}  // namespace matchboost::io
