// The Middlebury stereo layouts (vision.middlebury.edu/stereo/data):
//  * 2005/2006 scenes: view1.png (left), view5.png (right), disp1.png (and disp5.png, the
//    right view's, where present), 8-bit, 0 unknown,
//    disparity = value / 3 in ThirdSize, / 2 in HalfSize, / 1 in FullSize folders;
//  * the v2 evaluation set (tsukuba, venus, teddy, cones): imL.png, imR.png,
//    groundtruth.png = disparity * scale, info.txt (line 1 the scale, line 2 the largest
//    disparity), nonocc.png (255 = non-occluded and evaluated), disc.png (255 = near a
//    depth discontinuity, 128 = occluded);
//  * 2001: left.png, right.png, ground.png = disparity * 8;
//  * 2014: im0.png, im1.png, disp0GT.pfm (or disp0.pfm), inf = unknown; mask0nocc.png
//    (255 = non-occluded) and calib.txt's ndisp when present.
#include "host/datasets/layouts.hpp"

#include "host/io/pfm.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace matchboost::datasets {

namespace {

// The disparity divisor a 2005/2006 folder's size variant implies, from the nearest
// folder on its path named for one (ThirdSize, HalfSize, FullSize, *_third, ...).
double size_variant_divisor(const fs::path& folder) {
  for (fs::path p = fs::weakly_canonical(folder); !p.empty() && p != p.root_path(); p = p.parent_path()) {
    std::string name = p.filename().string();
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (name.find("third") != std::string::npos) return 3.0;
    if (name.find("half") != std::string::npos) return 2.0;
    if (name.find("full") != std::string::npos) return 1.0;
  }
  throw std::runtime_error(folder.string() +
                           ": a Middlebury 2005/2006 scene, but no folder on its path names its size (ThirdSize, "
                           "HalfSize or FullSize: disparities stored x3, x2, x1)");
}

bool list_2006(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  if (!is_file(folder / "view1.png") || !is_file(folder / "view5.png") || !is_file(folder / "disp1.png")) return false;
  PairEntry e = make_entry(kMiddlebury2006, base, folder / "view1.png", folder / "view5.png", folder / "disp1.png");
  e.truth_divisor = size_variant_divisor(folder);
  if (is_file(folder / "disp5.png")) e.second_truth_path = (folder / "disp5.png").string();
  out.push_back(std::move(e));
  return true;
}

GroundTruthPair read_grey_truth(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  pair.disparity = read_grey_disparity(entry.truth_path, entry.truth_divisor);
  return pair;
}

// info.txt: the ground truth's scale, then the largest disparity, one integer a line.
void read_v2_info(const std::string& path, PairEntry& entry) {
  std::ifstream in(path);
  int scale = 0, max_disparity = 0;
  if (!(in >> scale >> max_disparity) || scale <= 0 || max_disparity <= 0)
    throw std::runtime_error(path + ": expected two positive integers (ground-truth scale, largest disparity)");
  entry.truth_divisor = scale;
  entry.max_disparity = max_disparity;
}

bool list_v2(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  if (!is_file(folder / "imL.png") || !is_file(folder / "imR.png") || !is_file(folder / "groundtruth.png")) return false;
  PairEntry e = make_entry(kMiddleburyV2, base, folder / "imL.png", folder / "imR.png", folder / "groundtruth.png");
  read_v2_info(required_file((folder / "info.txt").string()), e);
  // Both masks are optional: their slots hold "" where the file is missing.
  for (const char* mask : {"nonocc.png", "disc.png"})
    e.extra_paths.push_back(is_file(folder / mask) ? (folder / mask).string() : std::string());
  out.push_back(std::move(e));
  return true;
}

GroundTruthPair read_v2(const PairEntry& entry) {
  GroundTruthPair pair = read_grey_truth(entry);
  // A slot beyond the list (an entry whose masks were cleared) is a mask not provided.
  const auto mask_path = [&](std::size_t slot) { return slot < entry.extra_paths.size() ? entry.extra_paths[slot] : std::string(); };
  if (const std::string nonocc = mask_path(0); !nonocc.empty()) pair.nonoccluded = read_labels(nonocc);
  if (const std::string disc = mask_path(1); !disc.empty()) pair.near_discontinuities = read_labels(disc) == 255;
  return pair;
}

bool list_2001(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  if (!is_file(folder / "left.png") || !is_file(folder / "right.png") || !is_file(folder / "ground.png")) return false;
  PairEntry e = make_entry(kMiddlebury2001, base, folder / "left.png", folder / "right.png", folder / "ground.png");
  e.truth_divisor = 8.0;
  out.push_back(std::move(e));
  return true;
}

// calib.txt's "ndisp=N", a conservative bound on the disparities; 0 when absent.
int read_ndisp(const fs::path& calib) {
  if (!is_file(calib)) return 0;
  std::ifstream in(calib);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("ndisp=", 0) == 0) {
      try {
        return std::stoi(line.substr(6));
      } catch (const std::exception&) {
        throw std::runtime_error(calib.string() + ": ndisp is not an integer: '" + line + "'");
      }
    }
  return 0;
}

bool list_2014(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  if (!is_file(folder / "im0.png") || !is_file(folder / "im1.png")) return false;
  const fs::path truth = is_file(folder / "disp0GT.pfm") ? folder / "disp0GT.pfm" : folder / "disp0.pfm";
  if (!is_file(truth)) return false;
  PairEntry e = make_entry(kMiddlebury2014, base, folder / "im0.png", folder / "im1.png", truth);
  e.max_disparity = read_ndisp(folder / "calib.txt");
  if (is_file(folder / "mask0nocc.png")) e.extra_paths.push_back((folder / "mask0nocc.png").string());
  out.push_back(std::move(e));
  return true;
}

GroundTruthPair read_2014(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  cv::Mat disparity = io::read_pfm(entry.truth_path);
  if (disparity.type() != CV_32FC1) throw std::runtime_error(entry.truth_path + ": expected a one-channel PFM (Pf)");
  disparity.setTo(std::numeric_limits<float>::quiet_NaN(), disparity == std::numeric_limits<float>::infinity());
  pair.disparity = disparity;
  if (!entry.extra_paths.empty()) pair.nonoccluded = read_labels(entry.extra_paths[0]) == 255;
  return pair;
}

}  // namespace

const Layout kMiddlebury2006{"middlebury2006", Task::stereo, list_2006, read_grey_truth, nullptr};
const Layout kMiddleburyV2{"middlebury_v2", Task::stereo, list_v2, read_v2, nullptr};
const Layout kMiddlebury2001{"middlebury2001", Task::stereo, list_2001, read_grey_truth, nullptr};
const Layout kMiddlebury2014{"middlebury2014", Task::stereo, list_2014, read_2014, nullptr};

}  // namespace matchboost::datasets
