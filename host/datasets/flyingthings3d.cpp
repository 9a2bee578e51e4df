// FlyingThings3D / SceneFlow (Mayer et al. 2016), one folder per sequence as the shared
// data holds it: RGB_cleanpass/{left,right}/<frame>.png, disparity/left/<frame>.pfm
// (float32, positive, left-image disparity) and, when present, occlusion/left/<frame>.png
// (255 = occluded in the right image).
#include "host/datasets/layouts.hpp"

#include "host/io/pfm.hpp"

#include <stdexcept>

namespace matchboost::datasets {

namespace {

bool list_flyingthings(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  const fs::path left = folder / "RGB_cleanpass" / "left", truth_folder = folder / "disparity" / "left";
  std::error_code error;
  if (!fs::is_directory(left, error) || !fs::is_directory(truth_folder, error)) return false;
  for (const fs::path& image : files_ending_with(left, ".png")) {
    const std::string frame = image.stem().string();
    PairEntry e = make_entry(kFlyingThings3d, base + "_" + frame, image, folder / "RGB_cleanpass" / "right" / image.filename(),
                             truth_folder / (frame + ".pfm"));
    required_file(e.second_path);
    required_file(e.truth_path);
    if (const fs::path occlusion = folder / "occlusion" / "left" / image.filename(); is_file(occlusion))
      e.extra_paths.push_back(occlusion.string());
    out.push_back(std::move(e));
  }
  return true;
}

GroundTruthPair read_flyingthings(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  pair.disparity = io::read_pfm(entry.truth_path);
  if (pair.disparity.type() != CV_32FC1) throw std::runtime_error(entry.truth_path + ": expected a one-channel PFM (Pf)");
  if (!entry.extra_paths.empty()) pair.nonoccluded = invert_mask(read_labels(entry.extra_paths[0]));
  return pair;
}

}  // namespace

const Layout kFlyingThings3d{"flyingthings3d", Task::stereo, list_flyingthings, read_flyingthings, nullptr};

}  // namespace matchboost::datasets
