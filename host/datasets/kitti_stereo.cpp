// KITTI stereo (cvlibs.net/datasets/kitti; devkit readme "Data format"): a folder with
// the left and right images in two subfolders and 16-bit disparity PNGs (value / 256,
// 0 invalid) for the frames that have ground truth:
//  * 2012: colored_0/, colored_1/, disp_noc/, disp_occ/;
//  * 2015: image_2/, image_3/, disp_noc_0/, disp_occ_0/.
// The pair's disparity is disp_occ (every measured pixel); its non-occluded mask is where
// disp_noc is valid. A folder with only one of the two uses that one (disp_noc alone is
// both the disparity and the mask). Listed with or without truth (the testing folders,
// the frames _11), every left image with its right one is a pair.
#include "host/datasets/layouts.hpp"

#include "host/datasets/scaling.hpp"
#include "host/io/kitti_png.hpp"

namespace matchboost::datasets {

namespace {

struct KittiFolders {
  const char *left, *right, *noc, *occ;
};

constexpr KittiFolders k2012{"colored_0", "colored_1", "disp_noc", "disp_occ"};
constexpr KittiFolders k2015{"image_2", "image_3", "disp_noc_0", "disp_occ_0"};

// The frames of a KITTI folder: those with a disparity map or, when `with_truth_only` is
// false, every left image (frames without ground truth get an empty truth_path).
bool list_kitti(const Layout& layout, const KittiFolders& f, const fs::path& folder, const std::string& base,
                bool with_truth_only, std::vector<PairEntry>& out) {
  std::error_code error;
  if (!fs::is_directory(folder / f.left, error) || !fs::is_directory(folder / f.right, error)) return false;
  const bool has_occ = fs::is_directory(folder / f.occ, error), has_noc = fs::is_directory(folder / f.noc, error);
  if (with_truth_only && !has_occ && !has_noc) return false;
  const fs::path truth_folder = folder / (has_occ ? f.occ : f.noc);
  const std::vector<fs::path> frames =
      with_truth_only ? files_ending_with(truth_folder, ".png") : files_ending_with(folder / f.left, ".png");
  for (const fs::path& frame : frames) {
    const fs::path name = frame.filename(), truth = truth_folder / name;
    const bool has_truth = (has_occ || has_noc) && is_file(truth);
    PairEntry e = make_entry(layout, base + "_" + name.stem().string(), folder / f.left / name, folder / f.right / name,
                             has_truth ? truth : fs::path());
    required_file(e.first_path);
    required_file(e.second_path);
    if (has_truth && has_noc) e.extra_paths.push_back(required_file((folder / f.noc / name).string()));
    out.push_back(std::move(e));
  }
  return !frames.empty();
}

GroundTruthPair read_kitti(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  pair.disparity = io::read_kitti_disparity(required_file(entry.truth_path));
  if (!entry.extra_paths.empty()) {
    const cv::Mat noc = io::read_kitti_disparity(entry.extra_paths[0]);
    require_size(noc, entry.extra_paths[0], pair.first, entry.first_path);
    pair.nonoccluded = finite_mask(noc);
  }
  return pair;
}

bool list_2012(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  return list_kitti(kKitti2012, k2012, folder, base, true, out);
}
bool list_2015(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  return list_kitti(kKitti2015, k2015, folder, base, true, out);
}
bool list_any_2012(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  return list_kitti(kKitti2012, k2012, folder, base, false, out);
}
bool list_any_2015(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  return list_kitti(kKitti2015, k2015, folder, base, false, out);
}

}  // namespace

const Layout kKitti2012{"kitti2012", Task::stereo, list_2012, read_kitti, list_any_2012};
const Layout kKitti2015{"kitti2015", Task::stereo, list_2015, read_kitti, list_any_2015};

}  // namespace matchboost::datasets
