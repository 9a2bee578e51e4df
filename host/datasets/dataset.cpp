// Walking a folder for the layouts of a task, and scaling what a layout reads.
#include "host/datasets/dataset.hpp"

#include "host/datasets/layouts.hpp"
#include "host/datasets/scaling.hpp"

#include <algorithm>
#include <stdexcept>

namespace matchboost::datasets {

namespace {

const Layout* const kLayouts[] = {&kMiddlebury2006, &kMiddleburyV2, &kMiddlebury2001, &kMiddlebury2014,
                                  &kKitti2012,      &kKitti2015,    &kFlyingThings3d, &kSintel,
                                  &kMiddleburyFlow, &kFlyingChairs, &kCdnet,          &kLevir,
                                  &kSztaki,         &kOscd,           &kKittiRaw,       &kImagePairFolder};

// The name stem of a folder's pairs: its path below `root` with '/' as '_' (the root's
// own name when it is the root).
std::string name_base(const fs::path& root, const fs::path& folder) {
  fs::path relative = folder.lexically_relative(root);
  if (relative.empty() || relative == ".") {
    relative = fs::weakly_canonical(root).filename();
    if (relative.empty()) relative = "data";
  }
  std::string base = relative.generic_string();
  std::replace(base.begin(), base.end(), '/', '_');
  return base;
}

std::vector<fs::path> subfolders(const fs::path& folder) {
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.is_directory()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Pixels with ground truth: finite disparity / flow, a known change label.
cv::Mat known_truth(const GroundTruthPair& pair, Task task) {
  if (task == Task::change) return pair.change != kChangeUnknown;
  return finite_mask(task == Task::stereo ? pair.disparity : pair.flow);
}

void check_read(const GroundTruthPair& pair, Task task, const PairEntry& entry) {
  if (entry.truth_path.empty()) {
    if (!pair.disparity.empty() || !pair.flow.empty() || !pair.change.empty())
      throw std::logic_error(entry.layout + " read ground truth of a pair that has none");
    return;
  }
  const cv::Mat& truth = task == Task::stereo ? pair.disparity : task == Task::flow ? pair.flow : pair.change;
  const int type = task == Task::stereo ? CV_32FC1 : task == Task::flow ? CV_32FC2 : CV_8UC1;
  if (truth.empty() || truth.type() != type) throw std::logic_error(entry.layout + " read no " + task_name(task) + " ground truth");
  require_size(truth, entry.truth_path, pair.first, entry.first_path);
  if (!pair.nonoccluded.empty()) require_size(pair.nonoccluded, "the non-occlusion mask", pair.first, entry.first_path);
  if (!pair.near_discontinuities.empty())
    require_size(pair.near_discontinuities, "the depth-discontinuity mask", pair.first, entry.first_path);
}

}  // namespace

const char* task_name(Task task) {
  switch (task) {
    case Task::stereo: return "stereo";
    case Task::flow: return "flow";
    case Task::change: return "change";
  }
  return "?";
}

std::optional<Task> task_named(std::string_view mode) {
  for (const Task task : {Task::stereo, Task::flow, Task::change})
    if (mode == task_name(task)) return task;
  return std::nullopt;
}

std::vector<PairEntry> list_pairs(const std::string& root, Task task, Truth truth) {
  std::error_code error;
  if (!fs::is_directory(root, error)) throw std::runtime_error(root + ": no such folder");
  std::vector<PairEntry> pairs;
  std::vector<fs::path> pending{fs::path(root)};
  while (!pending.empty()) {
    const fs::path folder = pending.back();
    pending.pop_back();
    bool claimed = false;
    for (const Layout* layout : kLayouts) {
      const auto list = truth == Truth::optional && layout->list_with_or_without_truth
                            ? layout->list_with_or_without_truth
                            : layout->list;
      if (layout->task == task && list(folder, name_base(root, folder), pairs)) {
        claimed = true;
        break;
      }
    }
    if (claimed) continue;
    const std::vector<fs::path> children = subfolders(folder);
    pending.insert(pending.end(), children.rbegin(), children.rend());
  }
  if (pairs.empty()) {
    std::string known;
    for (const Layout* layout : kLayouts)
      if (layout->task == task) {
        if (!known.empty()) known += ", ";
        known += layout->name;
      }
    throw std::runtime_error(root + ": holds no " + std::string(task_name(task)) + " pairs" +
                             (truth == Truth::required ? " with ground truth" : "") + " of a known layout (" + known + ")");
  }
  std::sort(pairs.begin(), pairs.end(), [](const PairEntry& a, const PairEntry& b) { return a.name < b.name; });
  for (std::size_t i = 1; i < pairs.size(); ++i)
    if (pairs[i].name == pairs[i - 1].name)
      throw std::runtime_error(root + ": two pairs named '" + pairs[i].name + "' (" + pairs[i - 1].first_path + ", " +
                               pairs[i].first_path + ")");
  return pairs;
}

std::optional<PairEntry> second_view(const PairEntry& entry) {
  if (entry.second_truth_path.empty()) return std::nullopt;
  PairEntry view = entry;
  view.name = entry.name + "_second_view";
  std::swap(view.first_path, view.second_path);
  view.truth_path = entry.second_truth_path;
  view.second_truth_path = entry.truth_path;
  view.extra_paths.clear();  // masks belong to the first view
  view.mirrored = !entry.mirrored;
  return view;
}

namespace {

GroundTruthPair read_and_scale(const PairEntry& entry, Task task, double scale) {
  const auto layout = std::find_if(std::begin(kLayouts), std::end(kLayouts), [&](const Layout* l) { return entry.layout == l->name; });
  if (layout == std::end(kLayouts)) throw std::invalid_argument("unknown dataset layout '" + entry.layout + "'");
  if ((*layout)->task != task)
    throw std::invalid_argument(entry.first_path + ": a " + entry.layout + " pair has no " + task_name(task) + " ground truth");
  GroundTruthPair pair;
  if (entry.truth_path.empty()) read_images(entry, pair);  // a pair without ground truth, or one read without it
  else pair = (*layout)->read(entry);
  check_read(pair, task, entry);
  const cv::Size size = scaled_size(pair.first.size(), scale);
  if (size == pair.first.size()) return pair;

  pair.first = resize_image(pair.first, size);
  pair.second = resize_image(pair.second, size);
  if (entry.truth_path.empty()) return pair;
  if (!pair.nonoccluded.empty() || !pair.near_discontinuities.empty()) {
    const std::vector<int> sources = nearest_known_sources(known_truth(pair, task), size);
    for (cv::Mat* mask : {&pair.nonoccluded, &pair.near_discontinuities})
      if (!mask->empty()) *mask = gather_mask(*mask, sources, size);
  }
  if (task == Task::stereo) pair.disparity = scale_disparity(pair.disparity, size);
  if (task == Task::flow) pair.flow = scale_flow(pair.flow, size);
  if (task == Task::change) pair.change = scale_labels(pair.change, size, kChangeUnknown);
  return pair;
}

void mirror_left_right(GroundTruthPair& pair) {
  for (cv::Mat* m : {&pair.first, &pair.second, &pair.disparity, &pair.nonoccluded, &pair.near_discontinuities})
    if (!m->empty()) {
      cv::Mat mirrored;
      cv::flip(*m, mirrored, 1);
      *m = mirrored;
    }
}

}  // namespace

GroundTruthPair load_pair(const PairEntry& entry, Task task, double scale) {
  GroundTruthPair pair = read_and_scale(entry, task, scale);
  if (entry.mirrored) {
    if (task != Task::stereo) throw std::invalid_argument(entry.first_path + ": only stereo pairs can be read mirrored");
    mirror_left_right(pair);
  }
  return pair;
}

}  // namespace matchboost::datasets
