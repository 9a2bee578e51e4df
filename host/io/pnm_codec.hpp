#pragma once
// Binary portable any-maps (PGM "P5", PPM "P6"), as FlyingChairs and Middlebury 2001 store
// their frames.

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

namespace matchboost::io {

// The PGM (CV_8UC1 / CV_16UC1) or PPM (CV_8UC3 / CV_16UC3, B, G, R) in `bytes`; 16 bit
// when the maximum value exceeds 255, samples as stored (not rescaled to the maximum).
// std::runtime_error "<name>: not a readable PGM/PPM: <why>".
cv::Mat decode_pnm(std::string_view bytes, const std::string& name);

}  // namespace matchboost::io
