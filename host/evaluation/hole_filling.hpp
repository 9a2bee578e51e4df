#pragma once
// Filling the holes of a sparse disparity map the way the KITTI stereo devkit does before
// it scores a submission (io_disp.h, interpolateBackground), so that sparse results
// (StereoBM, a left-right-checked map) and dense ones are scored on the same pixels:
//  1. along each row, an interior run of holes takes the smaller of the two valid
//     disparities bounding it (the background: holes are mostly occlusions);
//  2. a run touching the left or right border takes its one valid neighbour in the row;
//  3. a column's holes above its first or below its last valid pixel (rows that had no
//     valid pixel at all) take that pixel's value.
// What the devkit leaves unfilled (a row without any valid pixel between rows with some,
// a map without any) becomes 0 here: the devkit scores its invalid marker there as a
// wrong disparity, and 0 is scored the same way against positive ground truth.
#include <opencv2/core.hpp>

namespace matchboost::evaluation {

// `disparity` CV_32FC1, any non-finite value a hole; returns the filled copy.
cv::Mat fill_disparity_holes(const cv::Mat& disparity);

}  // namespace matchboost::evaluation
