#pragma once
// The classical methods `matchboost eval --baselines` and `matchboost stereo --truth`
// score beside the learned matching function, run on the same pairs:
//  * stereo: OpenCV's StereoSGBM (Hirschmueller 2008; MODE_SGBM, the 5-direction
//    single-pass variant) and StereoBM, with the parameters of OpenCV's own sample
//    samples/cpp/stereo_match.cpp (SGBM: block 3, P1 = 8 * 3 * 3^2, P2 = 32 * 3 * 3^2,
//    preFilterCap 63, uniqueness 10; BM on grey images: block 9, preFilterCap 31,
//    textureThreshold 10, uniqueness 15; both: speckle window 100, speckle range 2 px,
//    disp12MaxDiff 1). numDisparities is the smallest multiple of 16 above the largest
//    disparity. Pixels they mark invalid are NaN (fill with hole_filling.hpp to score);
//  * flow: OpenCV's DIS optical flow (Kroeger et al. 2016), preset MEDIUM unless asked
//    otherwise, and Farnebäck's polynomial expansion (SCIA 2003) with the parameters of
//    OpenCV's sample samples/cpp/fback.cpp (pyramid scale 0.5, 3 levels, window 15,
//    3 iterations, polynomial neighbourhood 5, σ 1.2), both on grey frames;
//  * change: the absolute colour difference |B1-B2| + |G1-G2| + |R1-R2| (0..765),
//    thresholded; the threshold is the one that maximises the mean per-class recall on
//    training pairs (AbsDiffThreshold). And, unsupervised, change-vector analysis
//    (Malila 1980; Bovolo & Bruzzone, IEEE TGRS 2007): the length of each pixel's colour
//    difference vector, thresholded per pair by Otsu's method (IEEE SMC 1979).
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <span>

namespace matchboost::evaluation {

// The smallest multiple of 16 that is greater than max_disparity (>= 0).
int opencv_disparity_count(int max_disparity);

// left, right: CV_8UC3 BGR of one size. CV_32FC1 disparities, NaN where invalid.
cv::Mat sgbm_disparity(const cv::Mat& left, const cv::Mat& right, int max_disparity);
cv::Mat bm_disparity(const cv::Mat& left, const cv::Mat& right, int max_disparity);

// DIS's presets (cv::DISOpticalFlow::PRESET_*).
enum class DisPreset { ultrafast, fast, medium };
const char* dis_preset_name(DisPreset preset);  // "ultrafast", "fast", "medium"

// first, second: CV_8UC3 BGR of one size. CV_32FC2 (u, v), dense.
cv::Mat dis_flow(const cv::Mat& first, const cv::Mat& second, DisPreset preset = DisPreset::medium);
cv::Mat farneback_flow(const cv::Mat& first, const cv::Mat& second);

// CV_16UC1 L1 colour difference of two CV_8UC3 images of one size.
cv::Mat colour_difference(const cv::Mat& first, const cv::Mat& second);
// 255 where difference > threshold, else 0 (CV_8UC1).
cv::Mat threshold_difference(const cv::Mat& difference, int threshold);

// Change-vector analysis: 255 where the rounded Euclidean length of the B, G, R difference
// exceeds the Otsu threshold of its histogram over the pair (the level that maximises
// the between-class variance; ties: the smallest), else 0 (CV_8UC1).
cv::Mat change_vector_otsu(const cv::Mat& first, const cv::Mat& second);
// Otsu's threshold of a histogram: predict the upper class where level > t.
int otsu_threshold(std::span<const std::uint64_t> histogram);

// Histograms of the colour difference per class over training pairs, and the threshold
// t (predict change where difference > t) of the largest mean of the two recalls
// (ties: the smallest t).
class AbsDiffThreshold {
 public:
  static constexpr int kLevels = 766;
  // difference from colour_difference; labels the datasets' kChangeNone / kChangeYes /
  // kChangeUnknown (unknown pixels are skipped).
  void add(const cv::Mat& difference, const cv::Mat& labels);
  // std::runtime_error when the pairs added so far lack pixels of either class.
  int best_threshold() const;
  // The mean per-class recall at threshold t on the pairs added.
  double mean_recall(int threshold) const;

 private:
  std::array<std::uint64_t, kLevels> change_{}, none_{};
};

}  // namespace matchboost::evaluation
