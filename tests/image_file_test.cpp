// The image codecs (libpng, libjpeg-turbo, binary PGM/PPM) against OpenCV's imgcodecs, the
// independent reader and writer: every pixel equal, both ways, on generated files and on
// the real files in ../shared/data when they are there; damaged files refused by name.
#include "host/io/image_file.hpp"

#include "file_format_helpers.hpp"
#include "shared_data.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace matchboost::io {
namespace {

namespace fs = std::filesystem;
using testing::contents;
using testing::overwrite;

class ImageFile : public testing::TempFolderTest {};

// A deterministic image of `type` that uses the whole range of its depth.
cv::Mat noise(int rows, int cols, int type, int seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(m, cv::RNG::UNIFORM, 0, m.depth() == CV_16U ? 65536 : 256);
  return m;
}

void expect_same_pixels(const cv::Mat& actual, const cv::Mat& expected, const std::string& what) {
  ASSERT_EQ(cv::typeToString(actual.type()), cv::typeToString(expected.type())) << what;
  ASSERT_EQ(actual.size(), expected.size()) << what;
  EXPECT_EQ(cv::norm(actual, expected, cv::NORM_INF), 0.0) << what;
}

std::string message_of(const std::string& path) {
  return testing::load_error([](const std::string& p) { return read_image_unchanged(p); }, path);
}

TEST_F(ImageFile, PngRoundTripsEveryDepthAndChannelCountAndOpenCvAgrees) {
  for (const int depth : {CV_8U, CV_16U})
    for (const int channels : {1, 3, 4}) {
      const cv::Mat image = noise(13, 17, CV_MAKETYPE(depth, channels), channels + depth);
      const std::string what = cv::typeToString(image.type());
      write_png(file("ours.png"), image);
      expect_same_pixels(read_image_unchanged(file("ours.png")), image, what + " ours -> ours");
      expect_same_pixels(cv::imread(file("ours.png"), cv::IMREAD_UNCHANGED), image, what + " ours -> OpenCV");
      ASSERT_TRUE(cv::imwrite(file("theirs.png"), image));
      expect_same_pixels(read_image_unchanged(file("theirs.png")), image, what + " OpenCV -> ours");
    }
}

// Grey with alpha (written as PNG's grey + alpha type) reads as BGRA, as OpenCV reads it.
TEST_F(ImageFile, PngOfGreyWithAlphaReadsAsBgraAsOpenCvReadsIt) {
  for (const int depth : {CV_8U, CV_16U}) {
    write_png(file("ga.png"), noise(7, 9, CV_MAKETYPE(depth, 2), 11));
    const cv::Mat ours = read_image_unchanged(file("ga.png"));
    EXPECT_EQ(ours.channels(), 4);
    expect_same_pixels(ours, cv::imread(file("ga.png"), cv::IMREAD_UNCHANGED), "grey + alpha");
  }
}

TEST_F(ImageFile, PngOfOneBitGreyReadsAsOpenCvReadsIt) {
  const cv::Mat grey = noise(9, 21, CV_8UC1, 3) > 128;
  ASSERT_TRUE(cv::imwrite(file("bilevel.png"), grey, {cv::IMWRITE_PNG_BILEVEL, 1}));
  expect_same_pixels(read_image_unchanged(file("bilevel.png")), cv::imread(file("bilevel.png"), cv::IMREAD_UNCHANGED),
                     "1-bit grey");
  expect_same_pixels(read_image_unchanged(file("bilevel.png")), grey, "1-bit grey scaled to 0 / 255");
}

TEST_F(ImageFile, PngOfAnUnsupportedTypeIsRefusedNamingTheFile) {
  try {
    write_png(file("f.png"), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1)));
    ADD_FAILURE() << "a float image was encoded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file("f.png") + ": cannot encode a 2x2 CV_32FC1 image as PNG"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(file("f.png")));
}

TEST_F(ImageFile, JpegDecodesExactlyAsOpenCvDecodesIt) {
  for (const int type : {CV_8UC1, CV_8UC3}) {
    cv::Mat image = noise(37, 53, type, 5);
    cv::GaussianBlur(image, image, cv::Size(9, 9), 3.0);  // smooth, as camera images are
    ASSERT_TRUE(cv::imwrite(file("p.jpg"), image, {cv::IMWRITE_JPEG_QUALITY, 90}));
    const cv::Mat ours = read_image_unchanged(file("p.jpg"));
    expect_same_pixels(ours, cv::imread(file("p.jpg"), cv::IMREAD_UNCHANGED), cv::typeToString(type));
    EXPECT_LT(cv::norm(ours, image, cv::NORM_L1) / static_cast<double>(image.total() * image.elemSize()), 4.0)
        << "not the image that was encoded";
  }
}

TEST_F(ImageFile, TruncatedOrDamagedJpegIsRefusedNotFilledWithGrey) {
  ASSERT_TRUE(cv::imwrite(file("p.jpg"), noise(64, 64, CV_8UC3, 7)));
  const std::string good = contents(file("p.jpg"));
  overwrite(file("cut.jpg"), good.substr(0, good.size() * 2 / 3));
  EXPECT_NE(message_of(file("cut.jpg")).find(file("cut.jpg") + ": not a readable JPEG: "), std::string::npos) << message_of(file("cut.jpg"));
  overwrite(file("header.jpg"), good.substr(0, 40));
  EXPECT_NE(message_of(file("header.jpg")).find("not a readable JPEG"), std::string::npos) << message_of(file("header.jpg"));
}

TEST_F(ImageFile, BinaryPgmAndPpmReadAsOpenCvWritesThem) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC3}) {
    const cv::Mat image = noise(11, 19, type, type);
    const std::string name = file(CV_MAT_CN(type) == 1 ? "p.pgm" : "p.ppm");
    ASSERT_TRUE(cv::imwrite(name, image));
    expect_same_pixels(read_image_unchanged(name), image, cv::typeToString(type));
  }
}

TEST_F(ImageFile, PnmHeaderCommentsAreSkippedAndShortFilesRefused) {
  overwrite(file("c.pgm"), std::string("P5\n# a comment\n3 # another\n1\n255\n") + "\x01\x02\xff");
  const cv::Mat read = read_image_unchanged(file("c.pgm"));
  ASSERT_EQ(read.size(), cv::Size(3, 1));
  EXPECT_EQ(read.at<unsigned char>(0, 0), 1);
  EXPECT_EQ(read.at<unsigned char>(0, 2), 255);
  overwrite(file("short.ppm"), std::string("P6 4 4 255\n") + std::string(40, 'x'));
  EXPECT_NE(message_of(file("short.ppm")).find("not a readable PGM/PPM: the file ends inside the samples (40 bytes of 48)"),
            std::string::npos) << message_of(file("short.ppm"));
  overwrite(file("big.pgm"), "P5 70000 2 255\n");
  EXPECT_NE(message_of(file("big.pgm")).find("is not a size this reader accepts"), std::string::npos) << message_of(file("big.pgm"));
}

TEST_F(ImageFile, OtherContentIsRefusedNamingTheFileAndTheFormatsRead) {
  overwrite(file("x.gif"), "GIF89a");
  EXPECT_NE(message_of(file("x.gif")).find(file("x.gif") + ": not a readable image (PNG, JPEG and binary PGM/PPM are read"),
            std::string::npos) << message_of(file("x.gif"));
  overwrite(file("empty.png"), "");
  EXPECT_NE(message_of(file("empty.png")).find("an empty file"), std::string::npos) << message_of(file("empty.png"));
  EXPECT_NE(message_of(file("absent.png")).find(file("absent.png") + ": no such file"), std::string::npos);
  const std::string png = [&] { write_png(file("g.png"), noise(30, 30, CV_8UC3, 1)); return contents(file("g.png")); }();
  overwrite(file("cut.png"), png.substr(0, png.size() / 2));
  EXPECT_NE(message_of(file("cut.png")).find(file("cut.png") + ": not a readable PNG: "), std::string::npos) << message_of(file("cut.png"));
}

TEST_F(ImageFile, ReadColourGivesEightBitBgrFromEveryKind) {
  const cv::Mat wide = noise(5, 6, CV_16UC3, 2);
  write_png(file("wide.png"), wide);
  cv::Mat expected;
  wide.convertTo(expected, CV_8U, 1.0 / 257.0);
  expect_same_pixels(read_colour(file("wide.png")), expected, "16-bit colour scaled down");
  const cv::Mat grey = noise(5, 6, CV_8UC1, 3);
  write_png(file("grey.png"), grey);
  cv::Mat grey_bgr;
  cv::merge(std::vector<cv::Mat>{grey, grey, grey}, grey_bgr);
  expect_same_pixels(read_colour(file("grey.png")), grey_bgr, "grey expanded");
  const cv::Mat bgra = noise(5, 6, CV_8UC4, 4);
  write_png(file("bgra.png"), bgra);
  std::vector<cv::Mat> planes;
  cv::split(bgra, planes);
  planes.pop_back();
  cv::Mat bgr;
  cv::merge(planes, bgr);
  expect_same_pixels(read_colour(file("bgra.png")), bgr, "alpha dropped");
}

// The first file of each kind in each dataset folder (16-bit KITTI PNG, 8-bit PNG, CDnet
// JPEG, FlyingChairs PPM, ...), read by both readers.
TEST_F(ImageFile, SharedDataFilesReadAsOpenCvReadsThem) {
  const fs::path data = testing::shared_data_dir();
  if (!fs::is_directory(data)) GTEST_SKIP() << "no shared data at " << data << " (MATCHBOOST_SHARED_DIR)";
  std::map<std::string, fs::path> samples;  // "<kind>/<role>/<dataset> <extension>" -> first file
  for (const auto& entry : fs::recursive_directory_iterator(data)) {
    const std::string extension = entry.path().extension().string();
    if (extension != ".png" && extension != ".jpg" && extension != ".ppm" && extension != ".pgm") continue;
    const fs::path relative = fs::relative(entry.path(), data);
    std::string key;
    int depth = 0;
    for (auto part = relative.begin(); part != relative.end() && depth < 3; ++part, ++depth) key += part->string() + "/";
    samples.emplace(key + " " + extension, entry.path());
  }
  ASSERT_FALSE(samples.empty());
  for (const auto& [kind, path] : samples)
    expect_same_pixels(read_image_unchanged(path.string()), cv::imread(path.string(), cv::IMREAD_UNCHANGED), path.string());
}

}  // namespace
}  // namespace matchboost::io
