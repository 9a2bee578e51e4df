// Stereo pairs that come without ground truth, for the readers that take pairs with or
// without it (Truth::optional: `batch --dataset`, `train --unlabelled`):
//  * raw KITTI (cvlibs.net/datasets/kitti/raw_data.php): a drive folder with the
//    rectified colour cameras in image_02/data/ (left) and image_03/data/ (right), one
//    PNG per frame under the same name;
//  * a folder of one pair: left.png + right.png, or im0.png + im1.png (Middlebury 2014
//    without disp0.pfm), PNG or JPEG.
// Their `list` claims nothing: they have no pair with ground truth.
#include "host/datasets/layouts.hpp"

#include <array>
#include <stdexcept>
#include <utility>

namespace matchboost::datasets {

namespace {

bool no_pair_with_truth(const fs::path&, const std::string&, std::vector<PairEntry>&) { return false; }

// Never called: every entry of these layouts lacks truth_path, and load_pair reads such
// entries' images itself.
GroundTruthPair no_truth_to_read(const PairEntry& entry) {
  throw std::logic_error(entry.first_path + ": a " + entry.layout + " pair has no ground truth to read");
}

bool list_kitti_raw(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  const fs::path left = folder / "image_02" / "data", right = folder / "image_03" / "data";
  std::error_code error;
  if (!fs::is_directory(left, error) || !fs::is_directory(right, error)) return false;
  const std::vector<fs::path> frames = files_ending_with(left, ".png");
  for (const fs::path& frame : frames) {
    PairEntry e = make_entry(kKittiRaw, base + "_" + frame.stem().string(), frame, right / frame.filename(), fs::path());
    required_file(e.second_path);
    out.push_back(std::move(e));
  }
  return !frames.empty();
}

bool list_image_pair_folder(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  static constexpr std::array<std::pair<const char*, const char*>, 2> kNames{{{"left", "right"}, {"im0", "im1"}}};
  for (const auto& [first, second] : kNames)
    for (const char* extension : {".png", ".jpg", ".jpeg"}) {
      const fs::path left = folder / (std::string(first) + extension);
      if (!is_file(left)) continue;
      PairEntry e = make_entry(kImagePairFolder, base, left, folder / (std::string(second) + extension), fs::path());
      required_file(e.second_path);
      out.push_back(std::move(e));
      return true;
    }
  return false;
}

}  // namespace

const Layout kKittiRaw{"kitti_raw", Task::stereo, no_pair_with_truth, no_truth_to_read, list_kitti_raw};
const Layout kImagePairFolder{"image_pair", Task::stereo, no_pair_with_truth, no_truth_to_read, list_image_pair_folder};

}  // namespace matchboost::datasets
