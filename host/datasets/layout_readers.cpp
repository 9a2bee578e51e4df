#include "host/datasets/layouts.hpp"

#include "host/io/flo.hpp"
#include "host/io/image_file.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchboost::datasets {

namespace {

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

}  // namespace

bool is_file(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

std::vector<fs::path> files_ending_with(const fs::path& folder, const std::string& suffix) {
  std::vector<fs::path> files;
  std::error_code error;
  if (!fs::is_directory(folder, error)) return files;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.size() > suffix.size() && name.ends_with(suffix)) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

const std::string& required_file(const std::string& path) {
  if (!is_file(path)) throw std::runtime_error(path + ": no such file");
  return path;
}

cv::Mat read_labels(const std::string& path) {
  const cv::Mat image = io::read_image_unchanged(required_file(path));
  if (image.depth() != CV_8U) throw std::runtime_error(path + ": expected an 8-bit label image, got " + cv::typeToString(image.type()));
  if (image.channels() == 1) return image;
  std::vector<cv::Mat> planes;
  cv::split(image, planes);
  for (std::size_t c = 1; c < std::min<std::size_t>(planes.size(), 3); ++c)
    if (cv::countNonZero(planes[c] != planes[0]) > 0)
      throw std::runtime_error(path + ": a colour label image whose channels differ (expected grey labels)");
  return planes[0];
}

cv::Mat read_grey_disparity(const std::string& path, double divisor) {
  cv::Mat stored = io::read_image_unchanged(required_file(path));
  if (stored.depth() == CV_8U && stored.channels() != 1) stored = read_labels(path);
  if (stored.channels() != 1 || (stored.depth() != CV_8U && stored.depth() != CV_16U))
    throw std::runtime_error(path + ": expected an 8- or 16-bit grey disparity image, got " + cv::typeToString(stored.type()));
  cv::Mat disparity;
  stored.convertTo(disparity, CV_32F, 1.0 / divisor);
  disparity.setTo(std::numeric_limits<float>::quiet_NaN(), stored == 0);
  return disparity;
}

cv::Mat read_flow_with_unknown(const std::string& path) {
  cv::Mat flow = io::read_flo(required_file(path));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  flow.forEach<cv::Vec2f>([&](cv::Vec2f& f, const int*) {
    if (!(std::abs(f[0]) <= io::kFloUnknownAbove && std::abs(f[1]) <= io::kFloUnknownAbove)) f = cv::Vec2f(nan, nan);
  });
  return flow;
}

void set_flow_unknown(cv::Mat& flow, const cv::Mat& mask, const std::string& mask_path) {
  if (mask.size() != flow.size())
    throw std::runtime_error(mask_path + ": is " + size_text(mask) + " but the flow is " + size_text(flow));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  flow.setTo(cv::Scalar(nan, nan), mask != 0);
}

cv::Mat invert_mask(const cv::Mat& mask) {
  cv::Mat out = mask == 0;
  return out;
}

PairEntry make_entry(const Layout& layout, std::string name, const fs::path& first, const fs::path& second,
                     const fs::path& truth) {
  PairEntry e;
  e.name = std::move(name);
  e.layout = layout.name;
  e.first_path = first.string();
  e.second_path = second.string();
  e.truth_path = truth.string();
  return e;
}

void read_images(const PairEntry& entry, GroundTruthPair& pair) {
  pair.name = entry.name;
  pair.first_path = entry.first_path;
  pair.second_path = entry.second_path;
  pair.first = io::read_colour(entry.first_path);
  pair.second = io::read_colour(entry.second_path);
  require_size(pair.second, entry.second_path, pair.first, entry.first_path);
}

void require_size(const cv::Mat& image, const std::string& path, const cv::Mat& reference, const std::string& reference_path) {
  if (image.size() != reference.size())
    throw std::runtime_error(path + ": is " + size_text(image) + " but " + reference_path + " is " + size_text(reference));
}

}  // namespace matchboost::datasets
