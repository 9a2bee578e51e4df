#pragma once
// The ground-truth file readers the dataset layouts share, for tools that read one file
// (`matchboost stereo --truth`). All throw std::runtime_error naming the path.
#include <opencv2/core.hpp>

#include <string>

namespace matchboost::datasets {

// An 8-bit label image as CV_8UC1; a colour or palette file is accepted when its
// channels agree at every pixel (a grey image saved as RGB), refused otherwise.
cv::Mat read_labels(const std::string& path);
// An 8- or 16-bit grey disparity image: value / divisor, 0 = unknown (NaN).
cv::Mat read_grey_disparity(const std::string& path, double divisor);
// A .flo file with Middlebury's unknown (a component above 1e9) as NaN.
cv::Mat read_flow_with_unknown(const std::string& path);

}  // namespace matchboost::datasets
