// Every dataset layout of ../shared/data/README.md, on tiny fixtures written here: found
// by list_pairs, decoded by load_pair with its own scale factors and unknown markers,
// and refused with a message naming the file when it is malformed.

#include "host/datasets/dataset.hpp"
#include "host/io/flo.hpp"
#include "host/io/kitti_png.hpp"
#include "host/io/pfm.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

namespace matchboost::datasets {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 6, kH = 4;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

class DatasetReaders : public testing::TempFolderTest {
 protected:
  // A folder inside the temporary one, created with its parents.
  fs::path dir(const std::string& relative) const {
    const fs::path p = folder() / relative;
    fs::create_directories(p);
    return p;
  }
  static void image(const fs::path& path, int seed) {
    cv::Mat m(kH, kW, CV_8UC3);
    cv::randu(m, cv::Scalar::all(seed), cv::Scalar::all(seed + 100));
    ASSERT_TRUE(cv::imwrite(path.string(), m)) << path;
  }
  // An 8-bit grey image whose pixel (x, y) is value(x, y).
  template <typename F>
  static void grey(const fs::path& path, F value, int type = CV_8UC1) {
    cv::Mat m(kH, kW, type);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        if (type == CV_8UC1) m.at<unsigned char>(y, x) = static_cast<unsigned char>(value(x, y));
        else m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(value(x, y));
      }
    ASSERT_TRUE(cv::imwrite(path.string(), m)) << path;
  }
  static void text(const fs::path& path, const std::string& content) { std::ofstream(path) << content; }
  static cv::Mat flow_field(float u, float v) { return cv::Mat(kH, kW, CV_32FC2, cv::Scalar(u, v)); }

  static GroundTruthPair only(const std::string& root, Task task, const std::string& layout, double scale = 1.0) {
    const std::vector<PairEntry> pairs = list_pairs(root, task);
    EXPECT_EQ(pairs.size(), 1u);
    EXPECT_EQ(pairs.at(0).layout, layout);
    return load_pair(pairs.at(0), task, scale);
  }
};

TEST_F(DatasetReaders, Middlebury2006SizeVariantsDivideTheirOwnFactor) {
  for (const auto& [variant, divisor] : {std::pair{"ThirdSize", 3.0f}, {"HalfSize", 2.0f}, {"FullSize", 1.0f}}) {
    SCOPED_TRACE(variant);
    const fs::path scene = dir(std::string(variant) + "/Aloe");
    image(scene / "view1.png", 10);
    image(scene / "view5.png", 20);
    grey(scene / "disp1.png", [](int x, int) { return x == 0 ? 0 : 6 * x; });
    const GroundTruthPair p = only(scene.parent_path().string(), Task::stereo, "middlebury2006");
    EXPECT_EQ(p.name, "Aloe");
    EXPECT_TRUE(std::isnan(p.disparity.at<float>(0, 0)));
    EXPECT_FLOAT_EQ(p.disparity.at<float>(1, 3), 18.0f / divisor);
    EXPECT_TRUE(p.nonoccluded.empty());
    EXPECT_EQ(p.first.type(), CV_8UC3);
  }
  const fs::path unnamed = dir("scenes/Baby1");
  image(unnamed / "view1.png", 1);
  image(unnamed / "view5.png", 2);
  grey(unnamed / "disp1.png", [](int, int) { return 9; });
  try {
    list_pairs(unnamed.string(), Task::stereo);
    ADD_FAILURE() << "a scene without its size variant was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Baby1: a Middlebury 2005/2006 scene"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetReaders, SecondViewSwapsAndMirrorsImagesAndReadsTheSecondDisparity) {
  const fs::path scene = dir("ThirdSize/Cloth1");
  image(scene / "view1.png", 10);
  image(scene / "view5.png", 20);
  grey(scene / "disp1.png", [](int x, int) { return 3 * x; });
  grey(scene / "disp5.png", [](int x, int y) { return x == 1 ? 0 : 3 * (x + 1 + 10 * y); });
  const PairEntry entry = list_pairs(scene.parent_path().string(), Task::stereo).at(0);
  const std::optional<PairEntry> view = second_view(entry);
  ASSERT_TRUE(view.has_value());
  EXPECT_EQ(view->name, "Cloth1_second_view");
  const GroundTruthPair first = load_pair(entry, Task::stereo);
  const GroundTruthPair second = load_pair(*view, Task::stereo);
  EXPECT_EQ(second.first_path, first.second_path);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int mirror_x = kW - 1 - x;
      EXPECT_EQ(second.first.at<cv::Vec3b>(y, x), first.second.at<cv::Vec3b>(y, mirror_x));
      EXPECT_EQ(second.second.at<cv::Vec3b>(y, x), first.first.at<cv::Vec3b>(y, mirror_x));
      const float d = second.disparity.at<float>(y, x);
      if (mirror_x == 1) EXPECT_TRUE(std::isnan(d)) << x << "," << y;
      else EXPECT_FLOAT_EQ(d, static_cast<float>(mirror_x + 1 + 10 * y)) << x << "," << y;
    }
  // Seen twice from the second camera, the pair is the first view again.
  const GroundTruthPair back = load_pair(*second_view(*view), Task::stereo);
  EXPECT_EQ(cv::norm(back.first, first.first, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(back.disparity, first.disparity, cv::NORM_INF), 0.0);

  std::filesystem::remove(scene / "disp5.png");
  EXPECT_FALSE(second_view(list_pairs(scene.parent_path().string(), Task::stereo).at(0)).has_value());
}

TEST_F(DatasetReaders, MiddleburyV2ReadsScaleRangeAndMaskAndPaletteTruth) {
  const fs::path scene = dir("middlebury_v2/tsukuba");
  image(scene / "imL.png", 10);
  image(scene / "imR.png", 20);
  // Ground truth saved as 3 equal channels (as tsukuba's palette PNG decodes).
  cv::Mat truth(kH, kW, CV_8UC3, cv::Scalar::all(64));
  truth.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 0);
  cv::imwrite((scene / "groundtruth.png").string(), truth);
  grey(scene / "nonocc.png", [](int x, int) { return x < 3 ? 255 : 0; });
  text(scene / "info.txt", "16\n15");
  const std::vector<PairEntry> pairs = list_pairs((folder() / "middlebury_v2").string(), Task::stereo);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].name, "tsukuba");
  EXPECT_EQ(pairs[0].max_disparity, 15);
  const GroundTruthPair p = load_pair(pairs[0], Task::stereo);
  EXPECT_FLOAT_EQ(p.disparity.at<float>(2, 2), 4.0f);
  EXPECT_TRUE(std::isnan(p.disparity.at<float>(0, 1)));
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(0, 2), 255);
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(0, 3), 0);
  EXPECT_TRUE(p.near_discontinuities.empty());  // no disc.png yet

  // disc.png: 255 near a discontinuity, 128 occluded, 0 elsewhere; only 255 is the region.
  grey(scene / "disc.png", [](int x, int) { return x == 1 ? 255 : x == 4 ? 128 : 0; });
  const std::string v2 = (folder() / "middlebury_v2").string();
  const GroundTruthPair with_disc = load_pair(list_pairs(v2, Task::stereo).at(0), Task::stereo);
  EXPECT_EQ(with_disc.near_discontinuities.at<unsigned char>(2, 1), 255);
  EXPECT_EQ(with_disc.near_discontinuities.at<unsigned char>(2, 4), 0);
  EXPECT_EQ(with_disc.near_discontinuities.at<unsigned char>(2, 0), 0);
  // Mirrored with the pair, as the non-occlusion mask is.
  PairEntry mirrored = list_pairs(v2, Task::stereo).at(0);
  mirrored.mirrored = true;
  EXPECT_EQ(load_pair(mirrored, Task::stereo).near_discontinuities.at<unsigned char>(2, kW - 2), 255);
  // Resized with the pair.
  EXPECT_EQ(load_pair(mirrored, Task::stereo, 0.5).near_discontinuities.size(), cv::Size(kW / 2, kH / 2));
  // A disc.png alone, without nonocc.png, is still the discontinuity mask.
  fs::remove(scene / "nonocc.png");
  const GroundTruthPair disc_only = load_pair(list_pairs(v2, Task::stereo).at(0), Task::stereo);
  EXPECT_TRUE(disc_only.nonoccluded.empty());
  EXPECT_EQ(disc_only.near_discontinuities.at<unsigned char>(2, 1), 255);
  grey(scene / "nonocc.png", [](int x, int) { return x < 3 ? 255 : 0; });

  // A colour ground truth whose channels differ is not grey labels.
  truth.at<cv::Vec3b>(1, 1) = cv::Vec3b(1, 2, 3);
  cv::imwrite((scene / "groundtruth.png").string(), truth);
  EXPECT_THROW(load_pair(pairs[0], Task::stereo), std::runtime_error);
  text(scene / "info.txt", "sixteen\n");
  try {
    list_pairs(scene.string(), Task::stereo);
    ADD_FAILURE() << "a malformed info.txt was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("info.txt: expected two positive integers"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetReaders, Middlebury2001And2014) {
  const fs::path bull = dir("m2001/bull");
  image(bull / "left.png", 1);
  image(bull / "right.png", 2);
  grey(bull / "ground.png", [](int x, int) { return 8 * x; });
  const GroundTruthPair p2001 = only(bull.string(), Task::stereo, "middlebury2001");
  EXPECT_EQ(p2001.name, "bull");
  EXPECT_FLOAT_EQ(p2001.disparity.at<float>(3, 5), 5.0f);

  const fs::path adiron = dir("m2014/Adirondack-perfect");
  image(adiron / "im0.png", 1);
  image(adiron / "im1.png", 2);
  cv::Mat d(kH, kW, CV_32FC1, cv::Scalar(12.25f));
  d.at<float>(2, 4) = std::numeric_limits<float>::infinity();
  io::write_pfm((adiron / "disp0GT.pfm").string(), d);
  grey(adiron / "mask0nocc.png", [](int x, int) { return x == 0 ? 128 : 255; });
  text(adiron / "calib.txt", "cam0=[1 0 0; 0 1 0; 0 0 1]\ndoffs=0\nndisp=290\n");
  const std::vector<PairEntry> pairs = list_pairs(adiron.string(), Task::stereo);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].max_disparity, 290);
  const GroundTruthPair p = load_pair(pairs[0], Task::stereo);
  EXPECT_FLOAT_EQ(p.disparity.at<float>(0, 0), 12.25f);
  EXPECT_TRUE(std::isnan(p.disparity.at<float>(2, 4)));  // inf = unknown
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(1, 0), 0);    // 128 = occluded
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(1, 1), 255);
}

TEST_F(DatasetReaders, KittiBothYearsUseOccTruthAndNocMask) {
  for (const auto& [layout, left, right, noc, occ] :
       {std::tuple{"kitti2012", "colored_0", "colored_1", "disp_noc", "disp_occ"},
        std::tuple{"kitti2015", "image_2", "image_3", "disp_noc_0", "disp_occ_0"}}) {
    SCOPED_TRACE(layout);
    const fs::path root = dir(std::string(layout) + "/training");
    image(dir(std::string(layout) + "/training/" + left) / "000007_10.png", 1);
    image(root / left / "000007_11.png", 3);  // frame 11 has no ground truth: not a pair
    image(dir(std::string(layout) + "/training/" + right) / "000007_10.png", 2);
    cv::Mat all(kH, kW, CV_32FC1, cv::Scalar(30.5f)), nonocc = all.clone();
    all.at<float>(0, 0) = kNaN;
    nonocc.col(5).setTo(kNaN);
    io::write_kitti_disparity((dir(std::string(layout) + "/training/" + occ) / "000007_10.png").string(), all);
    io::write_kitti_disparity((dir(std::string(layout) + "/training/" + noc) / "000007_10.png").string(), nonocc);
    const GroundTruthPair p = only((folder() / layout).string(), Task::stereo, layout);
    EXPECT_EQ(p.name, "training_000007_10");
    EXPECT_FLOAT_EQ(p.disparity.at<float>(1, 5), 30.5f);
    EXPECT_TRUE(std::isnan(p.disparity.at<float>(0, 0)));
    EXPECT_EQ(p.nonoccluded.at<unsigned char>(1, 5), 0);
    EXPECT_EQ(p.nonoccluded.at<unsigned char>(1, 4), 255);
  }
}

TEST_F(DatasetReaders, PairsWithOrWithoutTruthTakeKittiFramesRawDrivesAndLeftRightFolders) {
  // KITTI 2015: frame 10 with truth, frame 11 without; a testing folder without any.
  const fs::path kitti = dir("rig/kitti2015/training");
  image(dir("rig/kitti2015/training/image_2") / "000007_10.png", 1);
  image(kitti / "image_2" / "000007_11.png", 3);
  image(dir("rig/kitti2015/training/image_3") / "000007_10.png", 2);
  image(kitti / "image_3" / "000007_11.png", 4);
  io::write_kitti_disparity((dir("rig/kitti2015/training/disp_noc_0") / "000007_10.png").string(),
                            cv::Mat(kH, kW, CV_32FC1, cv::Scalar(12.0f)));
  image(dir("rig/kitti2015/testing/image_2") / "000003_10.png", 5);
  image(dir("rig/kitti2015/testing/image_3") / "000003_10.png", 6);
  // Raw KITTI: image_02/data and image_03/data of a drive.
  image(dir("rig/2011_09_26_drive_0001_sync/image_02/data") / "0000000000.png", 7);
  image(dir("rig/2011_09_26_drive_0001_sync/image_03/data") / "0000000000.png", 8);
  // A folder of one pair, and Middlebury 2014's names without disp0.pfm.
  image(dir("rig/mine/frame1") / "left.png", 9);
  image(dir("rig/mine/frame1") / "right.png", 10);
  image(dir("rig/mine/frame2") / "im0.png", 11);
  image(dir("rig/mine/frame2") / "im1.png", 12);

  const std::vector<PairEntry> pairs = list_pairs((folder() / "rig").string(), Task::stereo, Truth::optional);
  std::vector<std::string> names, layouts;
  for (const PairEntry& e : pairs) {
    names.push_back(e.name);
    layouts.push_back(e.layout);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"2011_09_26_drive_0001_sync_0000000000", "kitti2015_testing_000003_10",
                                             "kitti2015_training_000007_10", "kitti2015_training_000007_11",
                                             "mine_frame1", "mine_frame2"}));
  EXPECT_EQ(layouts, (std::vector<std::string>{"kitti_raw", "kitti2015", "kitti2015", "kitti2015", "image_pair", "image_pair"}));
  for (const PairEntry& e : pairs) {
    SCOPED_TRACE(e.name);
    EXPECT_EQ(e.truth_path.empty(), e.name != "kitti2015_training_000007_10");
    const GroundTruthPair p = load_pair(e, Task::stereo, 0.5);
    EXPECT_EQ(p.first.size(), cv::Size(kW / 2, kH / 2));
    EXPECT_EQ(p.second.size(), p.first.size());
    EXPECT_EQ(p.disparity.empty(), e.truth_path.empty());
    EXPECT_TRUE(p.nonoccluded.empty() || !e.truth_path.empty());
  }
  EXPECT_FLOAT_EQ(load_pair(pairs.at(2), Task::stereo).disparity.at<float>(1, 1), 12.0f);

  // Pairs with ground truth only: the one KITTI frame; a folder without any is an error.
  const std::vector<PairEntry> with_truth = list_pairs((folder() / "rig").string(), Task::stereo);
  ASSERT_EQ(with_truth.size(), 1u);
  EXPECT_EQ(with_truth[0].name, "kitti2015_training_000007_10");
  try {
    list_pairs((folder() / "rig/mine").string(), Task::stereo);
    ADD_FAILURE() << "a folder without ground truth listed pairs with it";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mine: holds no stereo pairs with ground truth"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetReaders, PairWithoutItsSecondImageIsNamed) {
  image(dir("raw/drive/image_02/data") / "0000000004.png", 1);
  dir("raw/drive/image_03/data");
  image(dir("lr/frame") / "left.jpg", 1);
  for (const auto& [root, missing] : {std::pair{"raw", "image_03/data/0000000004.png"}, std::pair{"lr", "frame/right.jpg"}}) {
    try {
      list_pairs((folder() / root).string(), Task::stereo, Truth::optional);
      ADD_FAILURE() << root << ": listed a pair without its second image";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(missing) + ": no such file"), std::string::npos) << e.what();
    }
  }
}

TEST_F(DatasetReaders, FlyingThings3dPfmWithOcclusionMask) {
  const fs::path seq = dir("ft3d/A-0001-0006");
  image(dir("ft3d/A-0001-0006/RGB_cleanpass/left") / "0006.png", 1);
  image(dir("ft3d/A-0001-0006/RGB_cleanpass/right") / "0006.png", 2);
  cv::Mat d(kH, kW, CV_32FC1);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) d.at<float>(y, x) = 10.0f * static_cast<float>(y) + 0.5f;
  io::write_pfm((dir("ft3d/A-0001-0006/disparity/left") / "0006.pfm").string(), d);
  grey(dir("ft3d/A-0001-0006/occlusion/left") / "0006.png", [](int x, int) { return x == 2 ? 255 : 0; });
  const GroundTruthPair p = only(seq.string(), Task::stereo, "flyingthings3d");
  EXPECT_EQ(p.name, "A-0001-0006_0006");
  EXPECT_FLOAT_EQ(p.disparity.at<float>(3, 1), 30.5f);  // top row first
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(0, 2), 0);
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(0, 3), 255);
}

TEST_F(DatasetReaders, SintelInvalidAndOcclusionMasks) {
  const fs::path seq = dir("sintel/alley_1");
  image(seq / "frame_0009.png", 1);
  image(seq / "frame_0010.png", 2);
  io::write_flo((dir("sintel/alley_1/gt") / "frame_0009.flo").string(), flow_field(1.5f, -2.0f));
  grey(dir("sintel/alley_1/gt/invalid") / "frame_0009.png", [](int x, int y) { return x == 1 && y == 1 ? 255 : 0; });
  grey(dir("sintel/alley_1/gt/occlusions") / "frame_0009.png", [](int x, int) { return x == 4 ? 255 : 0; });
  const GroundTruthPair p = only((folder() / "sintel").string(), Task::flow, "sintel");
  EXPECT_EQ(p.name, "alley_1_frame_0009");
  EXPECT_EQ(fs::path(p.second_path).filename(), "frame_0010.png");
  EXPECT_EQ(p.flow.at<cv::Vec2f>(0, 0), cv::Vec2f(1.5f, -2.0f));
  EXPECT_TRUE(std::isnan(p.flow.at<cv::Vec2f>(1, 1)[0]));
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(2, 4), 0);
  EXPECT_EQ(p.nonoccluded.at<unsigned char>(2, 3), 255);
}

TEST_F(DatasetReaders, MiddleburyFlowUnknownAbove1e9AndFlyingChairsNamings) {
  const fs::path rubber = dir("flow/RubberWhale");
  image(rubber / "frame10.png", 1);
  image(rubber / "frame11.png", 2);
  cv::Mat f = flow_field(0.25f, 3.0f);
  f.at<cv::Vec2f>(2, 3) = cv::Vec2f(1.7e9f, 1.7e9f);
  io::write_flo((rubber / "flow10.flo").string(), f);

  const fs::path chairs = dir("flow/chairs");
  image(chairs / "0000004-img0.ppm", 1);
  image(chairs / "0000004-img1.ppm", 2);
  io::write_flo((chairs / "0000004-gt.flo").string(), flow_field(-1.0f, 0.0f));
  image(chairs / "00009_img1.ppm", 1);
  image(chairs / "00009_img2.ppm", 2);
  io::write_flo((chairs / "00009_flow.flo").string(), flow_field(2.0f, 2.0f));
  image(chairs / "0000001-img_0.png", 1);
  image(chairs / "0000001-img_1.png", 2);
  io::write_flo((chairs / "0000001-flow_01.flo").string(), flow_field(0.0f, -4.0f));
  grey(chairs / "0000001-occ_01.png", [](int x, int) { return x == 0 ? 255 : 0; });
  image(chairs / "0000002-img0.ppm", 1);  // no ground truth: not a pair

  const std::vector<PairEntry> pairs = list_pairs((folder() / "flow").string(), Task::flow);
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_EQ(pairs[0].name, "RubberWhale");
  EXPECT_EQ(pairs[1].name, "chairs_0000001");
  EXPECT_EQ(pairs[2].name, "chairs_0000004");
  EXPECT_EQ(pairs[3].name, "chairs_00009");
  const GroundTruthPair rw = load_pair(pairs[0], Task::flow);
  EXPECT_TRUE(std::isnan(rw.flow.at<cv::Vec2f>(2, 3)[1]));
  EXPECT_EQ(rw.flow.at<cv::Vec2f>(2, 2), cv::Vec2f(0.25f, 3.0f));
  const GroundTruthPair occ = load_pair(pairs[1], Task::flow);
  EXPECT_EQ(occ.flow.at<cv::Vec2f>(0, 0), cv::Vec2f(0.0f, -4.0f));
  EXPECT_EQ(occ.nonoccluded.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(occ.nonoccluded.at<unsigned char>(0, 1), 255);
  EXPECT_EQ(load_pair(pairs[2], Task::flow).flow.at<cv::Vec2f>(3, 5), cv::Vec2f(-1.0f, 0.0f));
  EXPECT_EQ(load_pair(pairs[3], Task::flow).flow.at<cv::Vec2f>(0, 0), cv::Vec2f(2.0f, 2.0f));
}

TEST_F(DatasetReaders, CdnetReferenceFrameAgainstEvaluatedFramesInsideTheTemporalRoi) {
  const fs::path seq = dir("cdnet/office");
  const fs::path input = dir("cdnet/office/input"), gt = dir("cdnet/office/groundtruth");
  for (const char* frame : {"000001", "000570", "000600", "000900"}) image(input / ("in" + std::string(frame) + ".jpg"), 5);
  text(seq / "temporalROI.txt", "570 700\n");
  const int labels[kW] = {0, 50, 85, 170, 255, 0};
  for (const char* frame : {"000570", "000600", "000900"})  // 900 lies outside the ROI
    grey(gt / ("gt" + std::string(frame) + ".png"), [&](int x, int) { return labels[x]; });
  const std::vector<PairEntry> pairs = list_pairs((folder() / "cdnet").string(), Task::change);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].name, "office_000570");
  EXPECT_EQ(fs::path(pairs[0].first_path).filename(), "in000001.jpg");
  EXPECT_EQ(fs::path(pairs[1].second_path).filename(), "in000600.jpg");
  const GroundTruthPair p = load_pair(pairs[0], Task::change);
  const unsigned char expected[kW] = {kChangeNone, kChangeNone, kChangeUnknown, kChangeUnknown, kChangeYes, kChangeNone};
  for (int x = 0; x < kW; ++x) EXPECT_EQ(p.change.at<unsigned char>(3, x), expected[x]) << x;

  grey(gt / "gt000600.png", [](int x, int) { return x == 3 ? 99 : 0; });
  try {
    load_pair(pairs[1], Task::change);
    ADD_FAILURE() << "an undefined CDnet label was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gt000600.png: value 99 at (3, 0) is not a label"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetReaders, LevirLabelsAndMissingImageNamed) {
  const fs::path levir = folder() / "levir";
  image(dir("levir/A") / "train_1.png", 1);
  image(dir("levir/B") / "train_1.png", 2);
  grey(dir("levir/label") / "train_1.png", [](int x, int) { return x < 2 ? 255 : 0; });
  const GroundTruthPair p = only(levir.string(), Task::change, "levir");
  EXPECT_EQ(p.name, "levir_train_1");
  EXPECT_EQ(p.change.at<unsigned char>(0, 1), kChangeYes);
  EXPECT_EQ(p.change.at<unsigned char>(0, 2), kChangeNone);
  grey(levir / "label" / "train_2.png", [](int, int) { return 0; });
  try {
    list_pairs(levir.string(), Task::change);
    ADD_FAILURE() << "a label without its images was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("A/train_2.png: no such file"), std::string::npos) << e.what();
  }
}

// SZTAKI AirChange and OSCD: one pair per folder under fixed names, named after the folder;
// a label outside 0 / 255 and a missing second image refused by name.
TEST_F(DatasetReaders, SztakiAndOscdOnePairPerFolder) {
  for (const auto& [layout, first, second, truth] :
       {std::tuple{"sztaki", "im1.png", "im2.png", "gt.png"}, std::tuple{"oscd", "img1.png", "img2.png", "cm.png"}}) {
    SCOPED_TRACE(layout);
    const fs::path root = folder() / layout;
    image(dir(std::string(layout) + "/Site_1") / first, 1);
    image(root / "Site_1" / second, 2);
    grey(root / "Site_1" / truth, [](int x, int) { return x < 2 ? 255 : 0; });
    const GroundTruthPair p = only(root.string(), Task::change, layout);
    EXPECT_EQ(p.name, "Site_1");
    EXPECT_EQ(p.change.at<unsigned char>(0, 1), kChangeYes);
    EXPECT_EQ(p.change.at<unsigned char>(0, 2), kChangeNone);
    image(dir(std::string(layout) + "/Site_2") / first, 3);
    grey(root / "Site_2" / truth, [](int, int) { return 0; });
    try {
      list_pairs(root.string(), Task::change);
      ADD_FAILURE() << "a pair without its second image was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("Site_2/" + std::string(second) + ": no such file"), std::string::npos) << e.what();
    }
    image(root / "Site_2" / second, 4);
    grey(root / "Site_2" / truth, [](int x, int) { return x == 0 ? 128 : 0; });
    const std::vector<PairEntry> pairs = list_pairs(root.string(), Task::change);
    ASSERT_EQ(pairs.size(), 2u);
    try {
      load_pair(pairs[1], Task::change, 1.0);
      ADD_FAILURE() << "a grey label was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(truth) + ": value 128 at (0, 0) is not a label"), std::string::npos)
          << e.what();
    }
  }
}

TEST_F(DatasetReaders, EmptyOrWrongTaskFolderIsAClearError) {
  const fs::path levir = folder() / "levir";
  image(dir("levir/A") / "x.png", 1);
  image(dir("levir/B") / "x.png", 2);
  grey(dir("levir/label") / "x.png", [](int, int) { return 0; });
  try {
    list_pairs(levir.string(), Task::stereo);
    ADD_FAILURE() << "a change dataset listed stereo pairs";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("levir: holds no stereo pairs with ground truth of a known layout (middlebury2006"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(list_pairs((folder() / "absent").string(), Task::flow), std::runtime_error);
  const PairEntry entry = list_pairs(levir.string(), Task::change).at(0);
  EXPECT_THROW(load_pair(entry, Task::flow), std::invalid_argument);
}

TEST_F(DatasetReaders, ScaleResizesImagesAndTruthWithoutMixingUnknown) {
  const fs::path scene = dir("m2001/bull");
  image(scene / "left.png", 1);
  image(scene / "right.png", 2);
  // Disparity 2 px everywhere except an unknown column 0 and a 4 px block at x >= 4.
  grey(scene / "ground.png", [](int x, int) { return x == 0 ? 0 : x >= 4 ? 32 : 16; });
  const GroundTruthPair p = only(scene.string(), Task::stereo, "middlebury2001", 0.5);
  ASSERT_EQ(p.first.size(), cv::Size(3, 2));
  ASSERT_EQ(p.second.size(), cv::Size(3, 2));
  // Output x = 0 covers source x 0..1: the known pixel 1 (2 px -> 1 px), not a blend with unknown.
  EXPECT_FLOAT_EQ(p.disparity.at<float>(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(p.disparity.at<float>(1, 1), 1.0f);  // source 2..3, both 2 px
  EXPECT_FLOAT_EQ(p.disparity.at<float>(0, 2), 2.0f);  // source 4..5, 4 px -> 2 px
}

}  // namespace
}  // namespace matchboost::datasets
