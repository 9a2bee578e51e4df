// PFM, KITTI PNG, Middlebury .flo and the colour previews: round trips, invalid pixels,
// damaged files, and the real files in ../shared/data when they are there.
#include "host/io/flo.hpp"
#include "host/io/kitti_png.hpp"
#include "host/io/pfm.hpp"
#include "host/io/preview.hpp"

#include "file_format_helpers.hpp"
#include "shared_data.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::io {
namespace {

namespace fs = std::filesystem;
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

using testing::contents;
using testing::overwrite;

class IoFormats : public testing::TempFolderTest {};


// Runs `call`, expecting a std::runtime_error naming `path` whose message contains `expected`.
template <class Call>
void expect_error(Call call, const std::string& path, const std::string& expected) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected: " << expected;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

// Bitwise equality, so NaNs compare equal to themselves.
void expect_bit_identical(const cv::Mat& a, const cv::Mat& b) {
  ASSERT_EQ(a.type(), b.type());
  ASSERT_EQ(a.size(), b.size());
  for (int y = 0; y < a.rows; ++y)
    ASSERT_EQ(std::memcmp(a.ptr(y), b.ptr(y), static_cast<std::size_t>(a.cols) * a.elemSize()), 0) << "row " << y;
}

cv::Mat pattern(int rows, int cols, int type) {
  cv::Mat m(rows, cols, type);
  float* p = m.ptr<float>(0);
  for (std::size_t i = 0; i < m.total() * static_cast<std::size_t>(m.channels()); ++i)
    p[i] = static_cast<float>(i) * 0.37f - 11.0f;
  return m;
}

// ---- PFM ----

using IoPfm = IoFormats;

TEST_F(IoPfm, RoundTripIsBitExactWithSpecialValues) {
  cv::Mat image = pattern(5, 7, CV_32FC1);
  image.at<float>(0, 0) = kNan;
  image.at<float>(1, 2) = std::numeric_limits<float>::infinity();
  image.at<float>(4, 6) = std::numeric_limits<float>::denorm_min();
  write_pfm(file("a.pfm"), image);
  expect_bit_identical(read_pfm(file("a.pfm")), image);
  EXPECT_EQ(contents(file("a.pfm")).substr(0, 10), "Pf\n7 5\n-1\n");
}

TEST_F(IoPfm, RowsAreStoredBottomToTopLittleEndian) {
  cv::Mat image(2, 1, CV_32FC1);
  image.at<float>(0, 0) = 1.0f;  // 0x3F800000
  image.at<float>(1, 0) = 2.0f;  // 0x40000000
  write_pfm(file("a.pfm"), image);
  EXPECT_EQ(contents(file("a.pfm")), std::string("Pf\n1 2\n-1\n\x00\x00\x00\x40\x00\x00\x80\x3F", 18));
}

TEST_F(IoPfm, ReadsBigEndianAndThreeChannelFiles) {
  overwrite(file("be.pfm"), std::string("Pf\n1 2\n1.0\n\x40\x00\x00\x00\x3F\x80\x00\x00", 19));
  const cv::Mat be = read_pfm(file("be.pfm"));
  ASSERT_EQ(be.type(), CV_32FC1);
  EXPECT_EQ(be.at<float>(0, 0), 1.0f);
  EXPECT_EQ(be.at<float>(1, 0), 2.0f);

  const cv::Mat colour = pattern(3, 4, CV_32FC3);
  write_pfm(file("c.pfm"), colour);
  EXPECT_EQ(contents(file("c.pfm")).substr(0, 3), "PF\n");
  expect_bit_identical(read_pfm(file("c.pfm")), colour);
}

TEST_F(IoPfm, DamagedFilesThrowNamingTheFile) {
  write_pfm(file("a.pfm"), pattern(3, 4, CV_32FC1));
  const std::string good = contents(file("a.pfm"));
  overwrite(file("a.pfm"), good.substr(0, good.size() - 1));
  expect_error([&] { read_pfm(file("a.pfm")); }, file("a.pfm"), "truncated PFM file: 4x3x1 floats need 48 bytes of data, the file has 47");
  overwrite(file("a.pfm"), "P6" + good.substr(2));
  expect_error([&] { read_pfm(file("a.pfm")); }, file("a.pfm"), "not a PFM file (wrong magic");
  overwrite(file("a.pfm"), "Pf\n4 x\n-1\n");
  expect_error([&] { read_pfm(file("a.pfm")); }, file("a.pfm"), "malformed PFM header: height 'x'");
  overwrite(file("a.pfm"), "Pf\n4 3\n0\n");
  expect_error([&] { read_pfm(file("a.pfm")); }, file("a.pfm"), "malformed PFM header: scale must be a non-zero number");
  overwrite(file("a.pfm"), good + "x");
  expect_error([&] { read_pfm(file("a.pfm")); }, file("a.pfm"), "corrupt PFM file");
}

TEST_F(IoPfm, WrongTypeAndUnwritableFolderLeaveNothing) {
  EXPECT_THROW(write_pfm(file("a.pfm"), cv::Mat(2, 2, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(write_pfm(file("a.pfm"), cv::Mat()), std::invalid_argument);
  expect_error([&] { write_pfm(file("missing/a.pfm"), pattern(2, 2, CV_32FC1)); }, file("missing/a.pfm"),
               "cannot create a temporary file in its folder: No such file or directory");
  EXPECT_TRUE(folder_empty());
}

// ---- KITTI disparity PNG ----

using IoKittiPng = IoFormats;

TEST_F(IoKittiPng, DisparityRoundTripsWithin1Over256AndKeepsInvalidPixels) {
  cv::Mat disparity = pattern(6, 9, CV_32FC1);  // values from -11 to about 9
  cv::Mat wide = disparity * 10.0f + 100.0f;   // and 0 to about 200
  wide.at<float>(0, 0) = kNan;
  wide.at<float>(0, 1) = 0.0f;
  wide.at<float>(0, 2) = -3.0f;
  wide.at<float>(0, 3) = kKittiMaxDisparity;
  wide.at<float>(0, 4) = 0.001f;  // would round to the invalid 0
  write_kitti_disparity(file("d.png"), wide);
  const cv::Mat back = read_kitti_disparity(file("d.png"));
  ASSERT_EQ(back.type(), CV_32FC1);
  for (int y = 0; y < wide.rows; ++y)
    for (int x = 0; x < wide.cols; ++x) {
      const float d = wide.at<float>(y, x);
      if (std::isnan(d) || d <= 0.0f)
        EXPECT_TRUE(std::isnan(back.at<float>(y, x))) << x << ", " << y;
      else if (x == 4 && y == 0)
        EXPECT_EQ(back.at<float>(y, x), 1.0f / 256.0f);
      else
        EXPECT_LE(std::abs(back.at<float>(y, x) - d), 0.5f / 256.0f) << x << ", " << y;
    }
  const cv::Mat raw = cv::imread(file("d.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 3), 65535);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 0), 0);
}

TEST_F(IoKittiPng, DisparityAboveTheMaximumThrowsAndWritesNothing) {
  cv::Mat disparity(2, 2, CV_32FC1, cv::Scalar(10.0f));
  disparity.at<float>(1, 0) = 256.0f;
  EXPECT_THROW(write_kitti_disparity(file("d.png"), disparity), std::invalid_argument);
  disparity.at<float>(1, 0) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(write_kitti_disparity(file("d.png"), disparity), std::invalid_argument);
  EXPECT_TRUE(folder_empty());
}

TEST_F(IoKittiPng, FlowRoundTripsExactlyOnThe1Over64GridWithInvalidPixels) {
  cv::Mat flow(4, 5, CV_32FC2);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x)
      flow.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(x * 37 - 80) / 64.0f, static_cast<float>(y * 1000 - 1500) / 64.0f);
  flow.at<cv::Vec2f>(0, 0) = cv::Vec2f(-512.0f, 511.984375f);  // the extremes
  flow.at<cv::Vec2f>(1, 1) = cv::Vec2f(kNan, 3.0f);
  flow.at<cv::Vec2f>(2, 2) = cv::Vec2f(kNan, kNan);
  write_kitti_flow(file("f.png"), flow);
  const cv::Mat back = read_kitti_flow(file("f.png"));
  ASSERT_EQ(back.type(), CV_32FC2);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) {
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      const cv::Vec2f b = back.at<cv::Vec2f>(y, x);
      if (std::isnan(f[0]) || std::isnan(f[1])) {
        EXPECT_TRUE(std::isnan(b[0]) && std::isnan(b[1])) << x << ", " << y;
      } else {
        EXPECT_EQ(b[0], f[0]) << x << ", " << y;
        EXPECT_EQ(b[1], f[1]) << x << ", " << y;
      }
    }
  // The devkit's channel order: R = u, G = v, B = valid (OpenCV reads B, G, R).
  const cv::Mat raw = cv::imread(file("f.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC3);
  EXPECT_EQ(raw.at<cv::Vec3w>(0, 0), cv::Vec3w(1, 65535, 0));
  EXPECT_EQ(raw.at<cv::Vec3w>(1, 1), cv::Vec3w(0, 0, 0));
}

TEST_F(IoKittiPng, FlowOutsideTheRangeIsClampedAsTheDevkitDoes) {
  const cv::Mat flow(1, 2, CV_32FC2, cv::Scalar(1000.0f, -1000.0f));
  write_kitti_flow(file("f.png"), flow);
  const cv::Mat back = read_kitti_flow(file("f.png"));
  EXPECT_EQ(back.at<cv::Vec2f>(0, 1), cv::Vec2f(511.984375f, -512.0f));
}

TEST_F(IoKittiPng, WrongKindsOfPngAndDamagedFilesThrowNamingTheFile) {
  cv::imwrite(file("grey8.png"), cv::Mat(3, 3, CV_8UC1, cv::Scalar(7)));
  expect_error([&] { read_kitti_disparity(file("grey8.png")); }, file("grey8.png"), "expected 16-bit single-channel, got CV_8UC1");
  expect_error([&] { read_kitti_flow(file("grey8.png")); }, file("grey8.png"), "expected 16-bit 3-channel, got CV_8UC1");
  write_kitti_disparity(file("d.png"), cv::Mat(8, 8, CV_32FC1, cv::Scalar(3.0f)));
  const std::string good = contents(file("d.png"));
  overwrite(file("d.png"), good.substr(0, good.size() / 2));
  expect_error([&] { read_kitti_disparity(file("d.png")); }, file("d.png"), "not a readable PNG: the file ends inside the image data");
  overwrite(file("d.png"), "GIF89a not a png");
  expect_error([&] { read_kitti_disparity(file("d.png")); }, file("d.png"), "not a readable image");
  expect_error([&] { read_kitti_flow(file("absent.png")); }, file("absent.png"), "no such file");
}

TEST_F(IoKittiPng, UnwritableFolderThrowsAndLeavesNothing) {
  overwrite(file("plain"), "x");
  expect_error([&] { write_kitti_disparity(file("plain/d.png"), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.0f))); },
               file("plain/d.png"), "cannot create a temporary file in its folder: Not a directory");
  expect_error([&] { write_kitti_flow(file("plain/f.png"), cv::Mat(2, 2, CV_32FC2, cv::Scalar(1.0f, 2.0f))); },
               file("plain/f.png"), "cannot create a temporary file in its folder: Not a directory");
  EXPECT_EQ(std::distance(fs::directory_iterator(folder()), fs::directory_iterator()), 1);
}

// ---- Middlebury .flo ----

using IoFlo = IoFormats;

TEST_F(IoFlo, RoundTripIsBitExactAndLayoutIsTheDocumentedOne) {
  cv::Mat flow = pattern(3, 4, CV_32FC2);
  flow.at<cv::Vec2f>(1, 1) = cv::Vec2f(1.5e9f, 1.5e9f);  // Middlebury's unknown: kept as stored
  write_flo(file("a.flo"), flow);
  const cv::Mat back = read_flo(file("a.flo"));
  expect_bit_identical(back, flow);
  EXPECT_EQ(back.at<cv::Vec2f>(1, 1)[0], 1.5e9f);
  const std::string bytes = contents(file("a.flo"));
  ASSERT_EQ(bytes.size(), 12u + 3 * 4 * 8);
  EXPECT_EQ(bytes.substr(0, 12), std::string("PIEH\x04\x00\x00\x00\x03\x00\x00\x00", 12));
  float first_u = 0.0f;
  std::memcpy(&first_u, bytes.data() + 12, 4);  // this test host is little-endian
  EXPECT_EQ(first_u, flow.at<cv::Vec2f>(0, 0)[0]);
}

TEST_F(IoFlo, DamagedFilesThrowNamingTheFile) {
  write_flo(file("a.flo"), pattern(3, 4, CV_32FC2));
  const std::string good = contents(file("a.flo"));
  overwrite(file("a.flo"), good.substr(0, good.size() - 4));
  expect_error([&] { read_flo(file("a.flo")); }, file("a.flo"), "truncated .flo file: 4x3 flow needs 96 bytes of data, the file has 92");
  overwrite(file("a.flo"), good.substr(0, 8));
  expect_error([&] { read_flo(file("a.flo")); }, file("a.flo"), "truncated .flo file: 8 bytes");
  overwrite(file("a.flo"), "PIEX" + good.substr(4));
  expect_error([&] { read_flo(file("a.flo")); }, file("a.flo"), "not a .flo file (wrong magic");
  overwrite(file("a.flo"), good + "x");
  expect_error([&] { read_flo(file("a.flo")); }, file("a.flo"), "corrupt .flo file");
  std::string negative = good;
  negative[11] = '\x80';  // height becomes negative
  overwrite(file("a.flo"), negative);
  expect_error([&] { read_flo(file("a.flo")); }, file("a.flo"), "corrupt .flo file: size 4x");
}

TEST_F(IoFlo, WrongTypeAndUnwritableFolderLeaveNothing) {
  EXPECT_THROW(write_flo(file("a.flo"), pattern(2, 2, CV_32FC1)), std::invalid_argument);
  expect_error([&] { write_flo(file("missing/a.flo"), pattern(2, 2, CV_32FC2)); }, file("missing/a.flo"),
               "cannot create a temporary file in its folder");
  EXPECT_TRUE(folder_empty());
}

// ---- previews ----

using IoPreview = IoFormats;

TEST_F(IoPreview, DisparityUsesTurboAndPaintsInvalidPixelsBlack) {
  cv::Mat disparity(1, 4, CV_32FC1);
  disparity.at<float>(0, 0) = 10.0f;
  disparity.at<float>(0, 1) = 20.0f;
  disparity.at<float>(0, 2) = kNan;
  disparity.at<float>(0, 3) = 99.0f;  // above max_d: clamped
  const cv::Mat colour = colourise_disparity(disparity, 10.0f, 20.0f);
  ASSERT_EQ(colour.type(), CV_8UC3);
  cv::Mat levels = (cv::Mat_<unsigned char>(1, 2) << 0, 255);
  cv::Mat expected;
  cv::applyColorMap(levels, expected, cv::COLORMAP_TURBO);
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 0), expected.at<cv::Vec3b>(0, 0));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 1), expected.at<cv::Vec3b>(0, 1));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 3), expected.at<cv::Vec3b>(0, 1));
  EXPECT_THROW(colourise_disparity(disparity, 5.0f, 5.0f), std::invalid_argument);
}

TEST_F(IoPreview, ChangeIsRedOverTheSecondImageInGrey) {
  const cv::Mat after(1, 3, CV_8UC3, cv::Scalar(200, 100, 50));
  cv::Mat probability = (cv::Mat_<float>(1, 3) << 0.9f, 0.5f, 0.1f);
  const cv::Mat overlay = overlay_change(after, probability);
  ASSERT_EQ(overlay.type(), CV_8UC3);
  cv::Mat grey;
  cv::cvtColor(after, grey, cv::COLOR_BGR2GRAY);
  const std::uint8_t g = grey.at<std::uint8_t>(0, 0);
  EXPECT_EQ(overlay.at<cv::Vec3b>(0, 0), cv::Vec3b(g / 2, g / 2, g / 2 + 128));  // changed: half red
  EXPECT_EQ(overlay.at<cv::Vec3b>(0, 1), cv::Vec3b(g, g, g));  // 0.5 is not more likely changed than not
  EXPECT_EQ(overlay.at<cv::Vec3b>(0, 2), cv::Vec3b(g, g, g));
  EXPECT_THROW(overlay_change(after, cv::Mat(1, 2, CV_32FC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(overlay_change(grey, probability), std::invalid_argument);
}

TEST_F(IoPreview, FlowFollowsTheMiddleburyWheel) {
  cv::Mat flow(1, 8, CV_32FC2);
  flow.at<cv::Vec2f>(0, 0) = cv::Vec2f(2.0f, 0.0f);  // right, at the maximum: pure red
  flow.at<cv::Vec2f>(0, 1) = cv::Vec2f(0.0f, 0.0f);  // no motion: white
  flow.at<cv::Vec2f>(0, 2) = cv::Vec2f(-2.0f, 0.0f);  // left: between green-cyan and cyan-blue
  flow.at<cv::Vec2f>(0, 3) = cv::Vec2f(4.0f, 0.0f);  // beyond the maximum: darkened red
  flow.at<cv::Vec2f>(0, 4) = cv::Vec2f(kNan, 0.0f);
  flow.at<cv::Vec2f>(0, 5) = cv::Vec2f(2e9f, 2e9f);  // Middlebury's unknown
  flow.at<cv::Vec2f>(0, 6) = cv::Vec2f(1.0f, 0.0f);  // half the maximum: half-saturated red
  flow.at<cv::Vec2f>(0, 7) = cv::Vec2f(0.0f, 2.0f);  // down (image rows grow downwards)
  const cv::Mat colour = colourise_flow(flow, 2.0f);
  ASSERT_EQ(colour.type(), CV_8UC3);
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // B, G, R
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 1), cv::Vec3b(255, 255, 255));
  // Left is wheel position 27 of 0..54 (RY 0-14, YG 15-20, GC 21-24, CB 25-35), two
  // steps into cyan -> blue: G = 1 - 2/11.
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 2), cv::Vec3b(255, static_cast<unsigned char>(std::lround(255.0f * 9.0f / 11.0f)), 0));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 0, 191));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 4), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 5), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 6), cv::Vec3b(128, 128, 255));
  // Down is position 13.5: red -> yellow, G = 13.5 / 15 of the way.
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 7), cv::Vec3b(0, static_cast<unsigned char>(std::lround(255.0f * 13.5f / 15.0f)), 255));
  EXPECT_THROW(colourise_flow(flow, 0.0f), std::invalid_argument);
}

TEST_F(IoPreview, WritePngIsAtomicAndReadable) {
  const cv::Mat colour = colourise_flow(pattern(8, 8, CV_32FC2), 20.0f);
  write_png(file("p.png"), colour);
  const cv::Mat back = cv::imread(file("p.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(back, colour, cv::NORM_INF), 0.0);
  expect_error([&] { write_png(file("missing/p.png"), colour); }, file("missing/p.png"), "cannot create a temporary file");
  EXPECT_EQ(std::distance(fs::directory_iterator(folder()), fs::directory_iterator()), 1);
}

// ---- the real files in ../shared/data ----

using testing::shared_data_dir;

// The KITTI devkit keeps its demo files in matlab_data/; accept them beside the readme too.
fs::path kitti_devkit_file(const std::string& name) {
  const fs::path devkit = shared_data_dir() / "formats" / "kitti2015_devkit";
  return fs::exists(devkit / name) ? devkit / name : devkit / "matlab_data" / name;
}

std::vector<fs::path> fixtures(const std::string& extension) {
  std::vector<fs::path> found;
  const fs::path folder = shared_data_dir() / "flow" / "fixtures";
  if (fs::is_directory(folder))
    for (const auto& entry : fs::directory_iterator(folder))
      if (entry.path().extension() == extension) found.push_back(entry.path());
  std::sort(found.begin(), found.end());
  return found;
}

using IoSharedData = IoFormats;

TEST_F(IoSharedData, FloFixturesReadAndRewriteByteForByte) {
  const auto files = fixtures(".flo");
  if (files.empty()) GTEST_SKIP() << "no .flo fixtures in " << shared_data_dir() / "flow" / "fixtures" << " (set MATCHBOOST_SHARED_DIR)";
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.string());
    const cv::Mat flow = read_flo(path.string());
    EXPECT_EQ(flow.size(), cv::Size(50, 50));
    double largest = 0.0;
    cv::minMaxIdx(cv::abs(flow.reshape(1)), nullptr, &largest);
    EXPECT_GT(largest, 0.0);
    EXPECT_LT(largest, 1e9);  // FlyingChairs crops: every pixel known
    write_flo(file("copy.flo"), flow);
    EXPECT_EQ(contents(file("copy.flo")), contents(path.string()));
  }
}

TEST_F(IoSharedData, PfmFixturesReadAndRewriteByteForByte) {
  const auto files = fixtures(".pfm");
  if (files.empty()) GTEST_SKIP() << "no .pfm fixtures in " << shared_data_dir() / "flow" / "fixtures" << " (set MATCHBOOST_SHARED_DIR)";
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.string());
    const cv::Mat image = read_pfm(path.string());
    EXPECT_EQ(image.type(), CV_32FC1);
    EXPECT_EQ(image.size(), cv::Size(50, 50));
    EXPECT_TRUE(cv::checkRange(image));
    write_pfm(file("copy.pfm"), image);
    EXPECT_EQ(contents(file("copy.pfm")), contents(path.string()));
  }
}

TEST_F(IoSharedData, KittiDisparityGroundTruthRoundTrips) {
  const fs::path path = kitti_devkit_file("disp_gt.png");
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent (set MATCHBOOST_SHARED_DIR)";
  const cv::Mat disparity = read_kitti_disparity(path.string());
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  int valid = 0;
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const std::uint16_t v = raw.at<std::uint16_t>(y, x);
      const float d = disparity.at<float>(y, x);
      if (v == 0) {
        ASSERT_TRUE(std::isnan(d));
      } else {
        ASSERT_EQ(d, static_cast<float>(v) / 256.0f);
        ++valid;
      }
    }
  EXPECT_GT(valid, raw.rows * raw.cols / 10);  // sparse laser ground truth, but not empty
  EXPECT_LT(valid, raw.rows * raw.cols);
  write_kitti_disparity(file("copy.png"), disparity);
  EXPECT_EQ(cv::norm(cv::imread(file("copy.png"), cv::IMREAD_UNCHANGED), raw, cv::NORM_INF), 0.0);
}

TEST_F(IoSharedData, KittiFlowGroundTruthRoundTrips) {
  const fs::path path = kitti_devkit_file("flow_gt.png");
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent (set MATCHBOOST_SHARED_DIR)";
  const cv::Mat flow = read_kitti_flow(path.string());
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC3);
  write_kitti_flow(file("copy.png"), flow);
  const cv::Mat copy = cv::imread(file("copy.png"), cv::IMREAD_UNCHANGED);
  int valid = 0;
  double largest = 0.0;
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const cv::Vec3w bgr = raw.at<cv::Vec3w>(y, x);
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      if (bgr[0] == 0) {
        ASSERT_TRUE(std::isnan(f[0]) && std::isnan(f[1]));
        ASSERT_EQ(copy.at<cv::Vec3w>(y, x)[0], 0);
        continue;
      }
      ASSERT_EQ(f[0], (static_cast<float>(bgr[2]) - 32768.0f) / 64.0f);  // u from R
      ASSERT_EQ(f[1], (static_cast<float>(bgr[1]) - 32768.0f) / 64.0f);  // v from G
      ASSERT_EQ(copy.at<cv::Vec3w>(y, x), cv::Vec3w(1, bgr[1], bgr[2]));
      largest = std::max({largest, std::abs(static_cast<double>(f[0])), std::abs(static_cast<double>(f[1]))});
      ++valid;
    }
  EXPECT_GT(valid, raw.rows * raw.cols / 10);
  EXPECT_GT(largest, 1.0);    // real motion
  EXPECT_LT(largest, 512.0);  // within the format's range
}

}  // namespace
}  // namespace matchboost::io
