#pragma once
// Inside host/datasets: one Layout per dataset layout, defined in the file of its family
// (middlebury_stereo.cpp, kitti_stereo.cpp, flyingthings3d.cpp, unlabelled_stereo.cpp,
// flow_datasets.cpp, change_datasets.cpp), and the readers they share. dataset.cpp walks folders with them
// and scales what they read.
#include "host/datasets/dataset.hpp"
#include "host/datasets/readers.hpp"

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace matchboost::datasets {

namespace fs = std::filesystem;

struct Layout {
  const char* name;  // PairEntry::layout
  Task task;
  // When `folder` itself is a dataset (or scene) of this layout, appends its pairs, named
  // `base` (one pair per folder) or `base` + "_" + an id, and returns true; else false.
  // Reads no pixels; throws std::runtime_error naming the file for a malformed side file.
  bool (*list)(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out);
  // Reads a pair with ground truth at its stored size: images, the task's ground truth,
  // masks (dataset.cpp reads an entry without truth_path itself: the images alone).
  GroundTruthPair (*read)(const PairEntry& entry);
  // As `list`, but also the folder's pairs without ground truth (their truth_path empty),
  // for Truth::optional; nullptr where the layout has no pair without (`list` serves).
  bool (*list_with_or_without_truth)(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out);
};

extern const Layout kMiddlebury2006, kMiddleburyV2, kMiddlebury2001, kMiddlebury2014;
extern const Layout kKitti2012, kKitti2015, kFlyingThings3d, kKittiRaw, kImagePairFolder;
extern const Layout kSintel, kMiddleburyFlow, kFlyingChairs;
extern const Layout kCdnet, kLevir, kSztaki, kOscd;

// --- shared readers (layout_readers.cpp); all throw std::runtime_error naming the path ---

bool is_file(const fs::path& path);
// The files directly in `folder` whose names end with `suffix`, sorted.
std::vector<fs::path> files_ending_with(const fs::path& folder, const std::string& suffix);
// `path` (a file a layout requires): "<path>: no such file" when it is missing.
const std::string& required_file(const std::string& path);

// Sets flow (CV_32FC2) to NaN where `mask` (CV_8UC1) is non-zero.
void set_flow_unknown(cv::Mat& flow, const cv::Mat& mask, const std::string& mask_path);
// 255 where `mask` is zero and 0 elsewhere (occlusion mask -> non-occluded mask).
cv::Mat invert_mask(const cv::Mat& mask);
// A pair entry with the given files.
PairEntry make_entry(const Layout& layout, std::string name, const fs::path& first, const fs::path& second,
                     const fs::path& truth);
// The pair's two images, read and checked to have the same size.
void read_images(const PairEntry& entry, GroundTruthPair& pair);
// Throws "<path>: is WxH but <reference> is W'xH'" unless the sizes agree.
void require_size(const cv::Mat& image, const std::string& path, const cv::Mat& reference, const std::string& reference_path);

}  // namespace matchboost::datasets
