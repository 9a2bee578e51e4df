// Optical-flow layouts; ground truth is Middlebury .flo (host/io/flo.hpp), a component
// above 1e9 meaning unknown in every one of them:
//  * MPI-Sintel, one folder per sequence as the shared data holds it: frame_N.png and
//    frame_N+1.png, gt/frame_N.flo, gt/invalid/frame_N.png (255 = no ground truth) and
//    gt/occlusions/frame_N.png (255 = occluded), the masks when present;
//  * Middlebury flow: frame10.png, frame11.png, flow10.flo;
//  * FlyingChairs, many pairs per folder: <id>-img0.ppm, <id>-img1.ppm, <id>-gt.flo (also
//    the original release's <id>_img1.ppm, <id>_img2.ppm, <id>_flow.flo, and
//    FlyingChairsOcc's <id>-img_0.png, <id>-img_1.png, <id>-flow_01.flo with
//    <id>-occ_01.png, 255 = occluded).
#include "host/datasets/layouts.hpp"

#include <cstdio>
#include <stdexcept>

namespace matchboost::datasets {

namespace {

// frame_0002 -> frame_0003, keeping the number's width.
std::string next_frame(const std::string& stem, const fs::path& source) {
  const std::size_t digits = stem.find_first_of("0123456789");
  if (stem.rfind("frame_", 0) != 0 || digits == std::string::npos)
    throw std::runtime_error(source.string() + ": a Sintel ground-truth file not named frame_<number>.flo");
  const std::string number = stem.substr(digits);
  char next[32];
  std::snprintf(next, sizeof next, "%0*lu", static_cast<int>(number.size()), std::stoul(number) + 1);
  return stem.substr(0, digits) + next;
}

bool list_sintel(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  const std::vector<fs::path> truths = files_ending_with(folder / "gt", ".flo");
  if (truths.empty() || files_ending_with(folder, ".png").empty()) return false;
  for (const fs::path& truth : truths) {
    const std::string frame = truth.stem().string();
    PairEntry e = make_entry(kSintel, base + "_" + frame, folder / (frame + ".png"),
                             folder / (next_frame(frame, truth) + ".png"), truth);
    required_file(e.first_path);
    required_file(e.second_path);
    // extra_paths: invalid mask, occlusion mask ("" when absent).
    for (const char* mask : {"invalid", "occlusions"}) {
      const fs::path path = folder / "gt" / mask / (frame + ".png");
      e.extra_paths.push_back(is_file(path) ? path.string() : "");
    }
    out.push_back(std::move(e));
  }
  return true;
}

void read_masks(const PairEntry& entry, GroundTruthPair& pair) {
  if (!entry.extra_paths[0].empty()) set_flow_unknown(pair.flow, read_labels(entry.extra_paths[0]), entry.extra_paths[0]);
  if (!entry.extra_paths[1].empty()) {
    pair.nonoccluded = invert_mask(read_labels(entry.extra_paths[1]));
    require_size(pair.nonoccluded, entry.extra_paths[1], pair.first, entry.first_path);
  }
}

GroundTruthPair read_flow_pair(const PairEntry& entry) {
  GroundTruthPair pair;
  read_images(entry, pair);
  pair.flow = read_flow_with_unknown(entry.truth_path);
  require_size(pair.flow, entry.truth_path, pair.first, entry.first_path);
  if (entry.extra_paths.size() == 2) read_masks(entry, pair);
  return pair;
}

bool list_middlebury_flow(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  if (!is_file(folder / "frame10.png") || !is_file(folder / "frame11.png") || !is_file(folder / "flow10.flo")) return false;
  out.push_back(make_entry(kMiddleburyFlow, base, folder / "frame10.png", folder / "frame11.png", folder / "flow10.flo"));
  return true;
}

struct ChairsNaming {
  const char *first, *second, *flow, *occlusion;  // suffixes after <id>; occlusion "" if none
};
constexpr ChairsNaming kChairsNamings[] = {
    {"-img0.ppm", "-img1.ppm", "-gt.flo", ""},
    {"_img1.ppm", "_img2.ppm", "_flow.flo", ""},
    {"-img_0.png", "-img_1.png", "-flow_01.flo", "-occ_01.png"},
};

bool list_flyingchairs(const fs::path& folder, const std::string& base, std::vector<PairEntry>& out) {
  bool any = false;
  for (const ChairsNaming& n : kChairsNamings)
    for (const fs::path& first : files_ending_with(folder, n.first)) {
      const std::string name = first.filename().string(), id = name.substr(0, name.size() - std::string(n.first).size());
      const fs::path flow = folder / (id + n.flow);
      if (!is_file(flow)) continue;  // a chairs image without ground truth (test split)
      PairEntry e = make_entry(kFlyingChairs, base + "_" + id, first, folder / (id + n.second), flow);
      required_file(e.second_path);
      if (*n.occlusion) e.extra_paths = {"", required_file((folder / (id + n.occlusion)).string())};
      out.push_back(std::move(e));
      any = true;
    }
  return any;
}

}  // namespace

const Layout kSintel{"sintel", Task::flow, list_sintel, read_flow_pair, nullptr};
const Layout kMiddleburyFlow{"middlebury_flow", Task::flow, list_middlebury_flow, read_flow_pair, nullptr};
const Layout kFlyingChairs{"flyingchairs", Task::flow, list_flyingchairs, read_flow_pair, nullptr};

}  // namespace matchboost::datasets
