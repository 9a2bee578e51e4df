// The readers on the real datasets of ../shared/data (README there), when this machine
// has them: every folder lists the pairs its README describes and one pair of each layout
// decodes to the documented size with plausible ground truth. Skipped without the data.

#include "host/datasets/dataset.hpp"
#include "host/datasets/scaling.hpp"
#include "shared_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

namespace matchboost::datasets {
namespace {

namespace fs = std::filesystem;

const fs::path kData = testing::shared_data_dir();

class RealData : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(kData / "stereo"))
      GTEST_SKIP() << "no real datasets at " << kData << " (see ../shared/data/README.md); reader fixtures cover the layouts";
  }
  static std::map<std::string, int> layouts(const std::vector<PairEntry>& pairs) {
    std::map<std::string, int> count;
    for (const PairEntry& p : pairs) ++count[p.layout];
    return count;
  }
  static std::size_t known(const cv::Mat& truth) { return static_cast<std::size_t>(cv::countNonZero(finite_mask(truth))); }
};

TEST_F(RealData, StereoFoldersAsDocumented) {
  const auto train = list_pairs((kData / "stereo/train").string(), Task::stereo);
  EXPECT_EQ(layouts(train), (std::map<std::string, int>{{"middlebury2006", 19}}));
  EXPECT_EQ(train.at(0).truth_divisor, 3.0);
  const auto eval = list_pairs((kData / "stereo/eval").string(), Task::stereo);
  EXPECT_EQ(layouts(eval), (std::map<std::string, int>{
                               {"flyingthings3d", 1}, {"kitti2012", 1}, {"kitti2015", 2}, {"middlebury2001", 1}, {"middlebury_v2", 4}}));
  for (const PairEntry& e : eval) {
    if (e.layout == "middlebury_v2" && e.name.ends_with("tsukuba")) {
      EXPECT_EQ(e.truth_divisor, 16.0);
      EXPECT_EQ(e.max_disparity, 15);
      const GroundTruthPair p = load_pair(e, Task::stereo);
      EXPECT_EQ(p.first.size(), cv::Size(384, 288));
      double lo = 0, hi = 0;
      cv::minMaxIdx(p.disparity, &lo, &hi, nullptr, nullptr, finite_mask(p.disparity));
      EXPECT_GE(lo, 1.0);
      EXPECT_LE(hi, 15.0);
      EXPECT_GT(cv::countNonZero(p.nonoccluded), 80000);
    }
    if (e.layout == "kitti2012") {
      const GroundTruthPair p = load_pair(e, Task::stereo, 0.5);
      EXPECT_EQ(p.first.size(), cv::Size(621, 188));
      EXPECT_GT(known(p.disparity), 10000u);
      EXPECT_FALSE(p.nonoccluded.empty());
    }
    if (e.layout == "kitti2015") {  // non-occluded ground truth only (no disp_occ_0)
      const GroundTruthPair p = load_pair(e, Task::stereo, 0.5);
      EXPECT_GT(known(p.disparity), 10000u);
    }
    if (e.layout == "flyingthings3d") {
      const GroundTruthPair p = load_pair(e, Task::stereo, 0.25);
      EXPECT_EQ(p.first.size(), cv::Size(240, 135));
      EXPECT_EQ(known(p.disparity), p.disparity.total());
    }
  }
}

TEST_F(RealData, FlowAndChangeFoldersAsDocumented) {
  EXPECT_EQ(layouts(list_pairs((kData / "flow/train").string(), Task::flow)),
            (std::map<std::string, int>{{"flyingchairs", 9}, {"middlebury_flow", 4}, {"sintel", 6}}));
  const auto eval = list_pairs((kData / "flow/eval").string(), Task::flow);
  EXPECT_EQ(layouts(eval), (std::map<std::string, int>{{"middlebury_flow", 2}, {"sintel", 2}}));
  const auto rubber_entry =
      std::find_if(eval.begin(), eval.end(), [](const PairEntry& e) { return e.name.ends_with("RubberWhale"); });
  ASSERT_NE(rubber_entry, eval.end());
  const GroundTruthPair rubber = load_pair(*rubber_entry, Task::flow);
  EXPECT_EQ(rubber.first.size(), cv::Size(584, 388));
  EXPECT_LT(cv::countNonZero(finite_mask(rubber.flow)), static_cast<int>(rubber.flow.total()));  // unknown became NaN
  EXPECT_EQ(layouts(list_pairs((kData / "flow/fixtures").string(), Task::flow)),
            (std::map<std::string, int>{{"flyingchairs", 2}}));

  const auto change = list_pairs((kData / "change/eval").string(), Task::change);
  EXPECT_EQ(layouts(change), (std::map<std::string, int>{{"cdnet", 24}, {"levir", 3}, {"oscd", 2}, {"sztaki", 2}}));
  const GroundTruthPair office = load_pair(change.at(0), Task::change);
  EXPECT_EQ(office.first.size(), cv::Size(360, 240));
  EXPECT_EQ(layouts(list_pairs((kData / "change/train").string(), Task::change)),
            (std::map<std::string, int>{{"cdnet", 24}, {"levir", 8}, {"oscd", 10}, {"sztaki", 10}}));
}

}  // namespace
}  // namespace matchboost::datasets
