// Change-detection layouts:
//  * CDnet 2014 (changedetection.net), one folder per sequence: input/inNNNNNN.jpg frames,
//    groundtruth/gtNNNNNN.png labels, temporalROI.txt ("first last" evaluated frame). Each
//    pair is the empty reference frame input/in000001.jpg against an evaluated frame with
//    a label file inside the temporal ROI. Labels: 255 moving = change; 0 static and 50
//    shadow = no change; 85 outside the ROI and 170 unknown motion = unknown.
//  * LEVIR-CD (Chen & Shi 2020): A/<name>.png (before), B/<name>.png (after),
//    label/<name>.png, 255 = changed, 0 = unchanged.
//  * SZTAKI AirChange (Benedek & Sziranyi 2009), one pair per folder: im1.png, im2.png,
//    gt.png (255 changed, 0 not).
//  * OSCD (Daudt et al. 2018), one pair per folder: img1.png (before), img2.png (after),
//    cm.png (255 changed, 0 not).
#include "host/datasets/layouts.hpp"

#include <fstream>
#include <stdexcept>

namespace matchboost::datasets {

namespace {

// Maps each stored label through `to_change`, which returns -1 for a value the format
// does not define: an error naming the file and the pixel.
template <typename Map>
cv::Mat map_labels(const std::string& path, Map to_change, const char* allowed) {
  cv::Mat labels = read_labels(path);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      unsigned char& v = labels.at<unsigned char>(y, x);
      const int mapped = to_change(v);
      if (mapped < 0)
        throw std::runtime_error(path + ": value " + std::to_string(v) + " at (" + std::to_string(x) + ", " +
                                 std::to_string(y) + ") is not a label (" + allowed + ")");
      v = static_cast<unsigned char>(mapped);
    }
  return labels;
}

void read_temporal_roi(const fs::path& path, long& first, long& last) {
  std::ifstream in(path);
  if (!(in >> first >> last) || first < 1 || last < first)
    throw std::runtime_error(path.string() + ": expected two frame numbers, first <= last");
}

bool list_cdnet(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  const fs::path roi = folder / "temporalROI.txt";
  std::error_code error;
  if (!is_file(roi) || !fs::is_directory(folder / "input", error) || !fs::is_directory(folder / "groundtruth", error))
    return false;
  long first = 0, last = 0;
  read_temporal_roi(roi, first, last);
  const fs::path reference = folder / "input" / "in000001.jpg";
  required_file(reference.string());
  for (const fs::path& truth : files_ending_with(folder / "groundtruth", ".png")) {
    const std::string stem = truth.stem().string();  // gtNNNNNN
    if (stem.size() != 8 || stem.rfind("gt", 0) != 0 || stem.find_first_not_of("0123456789", 2) != std::string::npos)
      throw std::runtime_error(truth.string() + ": a CDnet label file not named gtNNNNNN.png");
    const long frame = std::stol(stem.substr(2));
    if (frame < first || frame > last) continue;
    PairEntry e = make_entry(kCdnet, base + "_" + stem.substr(2), reference, folder / "input" / ("in" + stem.substr(2) + ".jpg"), truth);
    required_file(e.second_path);
    out.push_back(std::move(e));
  }
  return true;
}

GroundTruthPair read_cdnet(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  pair.change = map_labels(
      entry.truth_path,
      [](unsigned char v) {
        switch (v) {
          case 0: case 50: return int{kChangeNone};
          case 255: return int{kChangeYes};
          case 85: case 170: return int{kChangeUnknown};
          default: return -1;
        }
      },
      "0 static, 50 shadow, 85 outside the ROI, 170 unknown, 255 moving");
  return pair;
}

bool list_levir(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  std::error_code error;
  if (!fs::is_directory(folder / "A", error) || !fs::is_directory(folder / "B", error) ||
      !fs::is_directory(folder / "label", error))
    return false;
  for (const fs::path& label : files_ending_with(folder / "label", ".png")) {
    const fs::path name = label.filename();
    PairEntry e = make_entry(kLevir, base + "_" + name.stem().string(), folder / "A" / name, folder / "B" / name, label);
    required_file(e.first_path);
    required_file(e.second_path);
    out.push_back(std::move(e));
  }
  return true;
}

// The pair of a 0 / 255 change mask (LEVIR, SZTAKI, OSCD).
GroundTruthPair read_binary_change(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  pair.change = map_labels(
      entry.truth_path, [](unsigned char v) { return v == 0 ? int{kChangeNone} : v == 255 ? int{kChangeYes} : -1; },
      "0 unchanged, 255 changed");
  return pair;
}

// A folder holding one pair under fixed names: the pair named after the folder.
struct SinglePairNames {
  const char *first, *second, *truth;
};
bool list_single_pair(const Layout& layout, const SinglePairNames& names, const fs::path& folder,
                      const std::string& base, std::vector<PairEntry>& out) {
  if (!is_file(folder / names.truth) || !is_file(folder / names.first)) return false;
  PairEntry e = make_entry(layout, base, folder / names.first, folder / names.second, folder / names.truth);
  required_file(e.second_path);
  out.push_back(std::move(e));
  return true;
}

constexpr SinglePairNames kSztakiNames{"im1.png", "im2.png", "gt.png"}, kOscdNames{"img1.png", "img2.png", "cm.png"};
bool list_sztaki(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  return list_single_pair(kSztaki, kSztakiNames, folder, base, out);
}
bool list_oscd(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  return list_single_pair(kOscd, kOscdNames, folder, base, out);
}

}  // namespace

const Layout kCdnet{"cdnet", Task::change, list_cdnet, read_cdnet, nullptr};
const Layout kLevir{"levir", Task::change, list_levir, read_binary_change, nullptr};
const Layout kSztaki{"sztaki", Task::change, list_sztaki, read_binary_change, nullptr};
const Layout kOscd{"oscd", Task::change, list_oscd, read_binary_change, nullptr};

}  // namespace matchboost::datasets
