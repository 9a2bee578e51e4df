#pragma once
// Image pairs with ground truth, read from the field's dataset layouts (Middlebury
// 2001-2006 and 2014, KITTI 2012/2015, MPI-Sintel, FlyingChairs, CDnet 2014, LEVIR-CD):
// the one form that training (host/training/) and evaluation (`matchboost eval`) read.
#include "host/datasets/task.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace matchboost::datasets {

// One pair, decoded and scaled. Unknown ground truth is NaN (disparity, flow) or
// kChangeUnknown (change); a mask that a layout does not provide is empty.
struct GroundTruthPair {
  std::string name;                      // unique within its dataset, usable as a file name stem
  std::string first_path, second_path;   // the image files read
  cv::Mat first, second;                 // CV_8UC3 BGR, same size
  cv::Mat disparity;                     // stereo: CV_32FC1 left-image disparity in pixels at this scale, NaN unknown
  cv::Mat flow;                          // flow: CV_32FC2 (u, v) in pixels at this scale, NaN unknown
  cv::Mat change;                        // change: CV_8UC1, kChangeNone / kChangeYes / kChangeUnknown
  cv::Mat nonoccluded;                   // CV_8UC1, 255 where evaluated as non-occluded (empty: not provided)
  cv::Mat near_discontinuities;          // stereo: CV_8UC1, 255 at non-occluded pixels near a depth discontinuity
                                         // (Middlebury v2 disc.png; empty: not provided)
};

inline constexpr unsigned char kChangeNone = 0;
inline constexpr unsigned char kChangeYes = 255;
inline constexpr unsigned char kChangeUnknown = 128;

// Where a pair lives, before it is read (listing a dataset reads no pixels).
struct PairEntry {
  std::string name;
  std::string layout;  // e.g. "middlebury2006", "middlebury_v2", "kitti2012", "sintel", "flyingchairs", "cdnet", "levir", "sztaki", "oscd"
  std::string first_path, second_path, truth_path;
  std::vector<std::string> extra_paths;  // layout-specific (masks, ROI, ...)
  double truth_divisor = 1.0;  // stored ground-truth value / truth_divisor = pixels at stored size
  int max_disparity = 0;       // stereo: the largest disparity at stored size, where the dataset says (0: it does not)
  // Stereo: the second image's own disparity map, where the layout has one (Middlebury
  // 2005/2006 disp5.png); it makes second_view() possible.
  std::string second_truth_path;
  // Read mirrored left-right (images, truth and masks); second_view() sets it.
  bool mirrored = false;
};

// Which pairs a listing takes: those with ground truth of the task (training,
// evaluation), or every pair of images a layout recognises, with or without it (a batch,
// self-supervised training): then KITTI's frames without disparity maps, raw KITTI
// drives and folders of left/right images too (host/datasets/unlabelled_stereo.cpp).
enum class Truth { required, optional };

// Every pair under `root` (a dataset folder or a folder of them), recognised by layout,
// sorted by name. An entry without ground truth (Truth::optional only) has an empty
// truth_path. Throws std::runtime_error naming `root` when it holds none of `task`.
std::vector<PairEntry> list_pairs(const std::string& root, Task task, Truth truth = Truth::required);

// The pair seen from its second camera, as a pair of the same form: the second image
// becomes the reference, and both images and the second view's disparity are mirrored
// left-right, so that matches again lie at x2 = x1 - d with d >= 0 (a right-view
// disparity maps x_r to x_r + d; mirroring turns that into x - d). It doubles the scenes
// a stereo training set sees. nullopt where the entry has no second_truth_path.
std::optional<PairEntry> second_view(const PairEntry& entry);

// Reads and decodes one pair, images and ground truth resized by `scale` (1 = as stored;
// disparities and flow vectors are multiplied by it; see scaling.hpp for how); an entry
// without truth_path gives the images alone (every ground-truth Mat empty). Throws
// std::runtime_error naming the file and what is wrong.
GroundTruthPair load_pair(const PairEntry& entry, Task task, double scale = 1.0);

}  // namespace matchboost::datasets
