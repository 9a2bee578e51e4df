// End to end: `matchboost stereo`, `flow` and `change` on a small generated pair with a
// seeded random model, run as a user runs them, and their outputs read back.

#include "host/io/flo.hpp"
#include "host/datasets/scaling.hpp"
#include "host/io/kitti_png.hpp"
#include "host/io/npy.hpp"
#include "host/io/pfm.hpp"
#include "host/io/image_file.hpp"
#include "host/model/random_model.hpp"
#include "host/pipeline/compute_path.hpp"
#include "stack_fixtures.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace matchboost {
namespace {

namespace fs = std::filesystem;

class MatchCommand : public testing::TempFolderTest {
 protected:
  void SetUp() override {
    const cv::Mat left = testing::textured_image(kWidth, kHeight, 31);
    cv::Mat right;
    cv::copyMakeBorder(left(cv::Rect(2, 0, kWidth - 2, kHeight)), right, 0, 0, 0, 2, cv::BORDER_REFLECT);
    cv::imwrite(file("left.png"), left);
    cv::imwrite(file("right.png"), right);
    model::RandomModelParams params;
    params.stumps = 40;
    const StackConfig config = testing::sampled_config(left, 8);
    model::save_model(file("model.mbm"), model::random_model({config.codebooks.begin(), config.codebooks.end()}, params));
  }

  // Runs matchboost with `arguments`; returns its exit status, output in `output`.
  int run(const std::string& arguments, std::string* output = nullptr) const {
    const std::string log = file("log.txt");
    const int status = std::system((std::string(MATCHBOOST_BINARY) + " " + arguments + " > " + log + " 2>&1").c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    if (output) *output = text.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  static std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  static constexpr int kWidth = 41, kHeight = 27;
};

TEST_F(MatchCommand, StereoWritesEveryOutput) {
  const std::vector<std::string> path_flags = {"--path reference", "--path cpu", "--device lavapipe", ""};
  for (std::size_t i = 0; i < path_flags.size(); ++i) {
    const std::string& path_flag = path_flags[i];
    SCOPED_TRACE(path_flag);
    std::string log;
    const std::string out = file("stereo" + std::to_string(i));
    ASSERT_EQ(run("stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                      out + " --min-disparity -1 --max-disparity 5 " + path_flag,
                  &log),
              0)
        << log;
    const io::NpyArray volume = io::read_npy(out + "/cost.npy");
    ASSERT_EQ(volume.shape, (std::vector<std::size_t>{kHeight, kWidth, 7}));
    // NaN exactly where x - d leaves the right image.
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        for (int k = 0; k < 7; ++k) {
          const int d = k - 1;
          const float c = volume.values[(static_cast<std::size_t>(y * kWidth + x)) * 7 + static_cast<std::size_t>(k)];
          ASSERT_EQ(std::isnan(c), x - d < 0 || x - d >= kWidth) << x << "," << y << "," << d;
        }
    const cv::Mat disparity = io::read_pfm(out + "/disparity.pfm");
    EXPECT_EQ(disparity.size(), cv::Size(kWidth, kHeight));
    double lo = 0, hi = 0;
    cv::minMaxIdx(disparity, &lo, &hi);
    EXPECT_GE(lo, -1.5);
    EXPECT_LE(hi, 5.5);
    EXPECT_EQ(io::read_kitti_disparity(out + "/disparity.png").size(), cv::Size(kWidth, kHeight));
    EXPECT_EQ(io::read_image_unchanged(out + "/valid.png").type(), CV_8UC1);
    EXPECT_EQ(io::read_image_unchanged(out + "/preview.png").channels(), 3);
    std::ifstream sidecar(out + "/cost.json");
    std::stringstream json;
    json << sidecar.rdbuf();
    EXPECT_NE(json.str().find("\"model_hash\""), std::string::npos);
    EXPECT_NE(json.str().find("\"shape\":[27,41,7]"), std::string::npos);
  }
}

// Every path writes the same bytes: the volume (NaNs included), the disparities, the
// masks and the previews; only cost.json's provenance says which ran. Without path
// options the run takes the default rule's path and says so.
TEST_F(MatchCommand, EveryPathWritesTheSameBytes) {
  const std::string common = "stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") +
                             " --min-disparity 0 --max-disparity 4 --crf-iterations 2 --out ";
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"ref", " --path reference"}, {"cpu", " --path cpu"}, {"lavapipe", " --device lavapipe"}, {"default", ""}};
  std::string log;
  for (const auto& [name, flags] : runs) ASSERT_EQ(run(common + file(name) + flags, &log), 0) << name << ": " << log;

  const PathChoice expected = choose_compute_path({});
  EXPECT_NE(log.find("stereo: path " + std::string(compute_path_name(expected.path)) + " (" + expected.reason + ")"),
            std::string::npos)
      << log;
  EXPECT_NE(read_text(file("default/cost.json")).find("\"path_reason\":\"" + expected.reason + "\""), std::string::npos);
  EXPECT_NE(read_text(file("lavapipe/cost.json")).find("\"path\":\"vulkan\""), std::string::npos);
  EXPECT_NE(read_text(file("cpu/cost.json")).find("\"path\":\"cpu\""), std::string::npos);

  // The CRF runs where the volume was computed, and on a device it is not exact
  // (host/crf/device_mean_field.hpp): its files are compared between the CPU paths.
  const std::vector<std::string> volume_outputs = {"cost.npy", "disparity.pfm", "disparity.png", "valid.png", "preview.png"};
  const std::vector<std::string> crf_outputs = {"disparity_crf.pfm", "confidence.png", "preview_crf.png"};
  for (const auto& [name, flags] : runs) {
    const bool on_cpu = name == "cpu" || (name == "default" && expected.path != ComputePath::vulkan);
    std::vector<std::string> compared = volume_outputs;
    if (on_cpu) compared.insert(compared.end(), crf_outputs.begin(), crf_outputs.end());
    for (const std::string& output : compared) {
      SCOPED_TRACE(name + "/" + output);
      const std::string bytes = read_text(file(name + "/" + output));
      EXPECT_FALSE(bytes.empty());
      EXPECT_TRUE(bytes == read_text(file("ref/" + output)));
    }
  }
}

TEST_F(MatchCommand, APathThatContradictsItsDeviceIsAUsageError) {
  const std::string pair = "stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") +
                           " --out " + file("bad");
  std::string log;
  EXPECT_EQ(run(pair + " --path cpu --device lavapipe", &log), 2);
  EXPECT_NE(log.find("the cpu path runs on the CPU"), std::string::npos) << log;
  EXPECT_EQ(run(pair + " --path fast", &log), 2);
  EXPECT_NE(log.find("--path is auto, reference, cpu or vulkan, got 'fast'"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(file("bad/cost.npy")));
}

// By default flow is refined to the frames' size: at --scale 0.5 the learned flow is at
// half size (flow_coarse.flo), the refined one at full size in .flo and KITTI's PNG.
TEST_F(MatchCommand, FlowIsRefinedToTheFramesSize) {
  std::string log;
  ASSERT_EQ(run("flow " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                    file("refined") + " --flow-range 2 --scale 0.5 --no-volume",
                &log),
            0)
      << log;
  EXPECT_NE(log.find("refined to " + std::to_string(kWidth) + "x" + std::to_string(kHeight)), std::string::npos) << log;
  const cv::Mat coarse = io::read_flo(file("refined/flow_coarse.flo"));
  EXPECT_EQ(coarse.size(), datasets::scaled_size(cv::Size(kWidth, kHeight), 0.5));
  EXPECT_EQ(io::read_image_unchanged(file("refined/valid_coarse.png")).size(), coarse.size());
  const cv::Mat flow = io::read_flo(file("refined/flow.flo"));
  ASSERT_EQ(flow.size(), cv::Size(kWidth, kHeight));
  // KITTI's PNG holds the same flow to its 1/64 px steps (and float rounding near 2^15).
  const cv::Mat kitti = io::read_kitti_flow(file("refined/flow.png"));
  ASSERT_EQ(kitti.size(), flow.size());
  EXPECT_LE(cv::norm(kitti, flow, cv::NORM_INF), 0.5 / 64 + 1e-4);
  EXPECT_EQ(io::read_image_unchanged(file("refined/preview.png")).size(), flow.size());
  EXPECT_FALSE(fs::exists(file("refined/valid.png")));
}

// A model that records its training scale and flow range is matched at them by default;
// --scale and --flow-range given say otherwise.
TEST_F(MatchCommand, FlowTakesTheModelsScaleAndRangeByDefault) {
  model::Model recorded = model::load_model(file("model.mbm"));
  recorded.training_config = "{\"trainer\":\"gentleboost\",\"task\":\"flow\",\"data\":\"frames at scale 0.5\","
                             "\"flow_range\":2}";
  model::save_model(file("recorded.mbm"), recorded);
  const cv::Size half = datasets::scaled_size(cv::Size(kWidth, kHeight), 0.5);
  std::string log;
  ASSERT_EQ(run("flow " + file("left.png") + " " + file("right.png") + " --model " + file("recorded.mbm") + " --out " +
                    file("auto") + " --no-refine",
                &log),
            0)
      << log;
  EXPECT_NE(log.find("scale 0.5, the model's training scale"), std::string::npos) << log;
  EXPECT_EQ(io::read_npy(file("auto/cost.npy")).shape,
            (std::vector<std::size_t>{static_cast<std::size_t>(half.height), static_cast<std::size_t>(half.width), 5, 5}));
  ASSERT_EQ(run("flow " + file("left.png") + " " + file("right.png") + " --model " + file("recorded.mbm") + " --out " +
                    file("given") + " --no-refine --scale 1 --flow-range 1",
                &log),
            0)
      << log;
  EXPECT_EQ(io::read_npy(file("given/cost.npy")).shape, (std::vector<std::size_t>{kHeight, kWidth, 3, 3}));
}

TEST_F(MatchCommand, FlowAndChangeWriteTheirOutputs) {
  std::string log;
  ASSERT_EQ(run("flow " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                    file("flow") + " --flow-range 2 --volume-dtype float16 --no-refine",
                &log),
            0)
      << log;
  EXPECT_EQ(io::read_npy(file("flow/cost.npy")).shape, (std::vector<std::size_t>{kHeight, kWidth, 5, 5}));
  const cv::Mat flow = io::read_flo(file("flow/flow.flo"));
  EXPECT_EQ(flow.size(), cv::Size(kWidth, kHeight));
  EXPECT_FALSE(fs::exists(file("flow/flow_crf.flo")));
  const cv::Mat valid = io::read_image_unchanged(file("flow/valid.png"));
  EXPECT_EQ(valid.type(), CV_8UC1);
  EXPECT_EQ(valid.size(), cv::Size(kWidth, kHeight));
  EXPECT_NE(log.find("of pixels pass inverse matching"), std::string::npos) << log;
  // Regularised over the 5 x 5 candidate vectors: every vector lies within their range
  // (the winner refined by at most half a step, and only between two neighbours).
  ASSERT_EQ(run("flow " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                    file("flow_crf") + " --flow-range 2 --path cpu --no-volume --crf --crf-iterations 2 --no-refine",
                &log),
            0)
      << log;
  EXPECT_NE(log.find("CRF (CPU reference): 2 mean-field iterations in "), std::string::npos) << log;
  EXPECT_NE(log.find(" ms (the first "), std::string::npos) << log;  // timed apart from the later ones
  const cv::Mat regularised = io::read_flo(file("flow_crf/flow_crf.flo"));
  ASSERT_EQ(regularised.size(), cv::Size(kWidth, kHeight));
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const cv::Vec2f v = regularised.at<cv::Vec2f>(y, x);
      ASSERT_TRUE(std::abs(v[0]) <= 2.0f && std::abs(v[1]) <= 2.0f) << x << "," << y << ": " << v[0] << ", " << v[1];
    }
  EXPECT_EQ(io::read_image_unchanged(file("flow_crf/preview_crf.png")).size(), cv::Size(kWidth, kHeight));
  EXPECT_EQ(run("flow " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                    file("flow_lrc") + " --crf --crf-lrc",
                &log),
            2);
  EXPECT_NE(log.find("--crf-lrc is a stereo check"), std::string::npos) << log;
  ASSERT_EQ(run("change " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                    file("change") + " --no-volume",
                &log),
            0)
      << log;
  EXPECT_FALSE(fs::exists(file("change/cost.npy")));
  const cv::Mat probability = io::read_image_unchanged(file("change/change.png"));
  EXPECT_EQ(probability.size(), cv::Size(kWidth, kHeight));
  // The mask is the probability's operating point: 255 exactly where it is above one half.
  const cv::Mat mask = io::read_image_unchanged(file("change/change_mask.png"));
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), probability.size());
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const int p = probability.at<unsigned char>(y, x), m = mask.at<unsigned char>(y, x);
      EXPECT_TRUE(m == 0 || m == 255);
      if (p >= 129) {
        EXPECT_EQ(m, 255) << x << "," << y;
      } else if (p <= 127) {
        EXPECT_EQ(m, 0) << x << "," << y;
      }
    }
}

TEST_F(MatchCommand, StereoCrfIsOnByDefaultAndOffWithNoCrf) {
  const std::string common = "stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") +
                             " --path cpu --no-volume --min-disparity 0 --max-disparity 5 --out ";
  std::string log;
  ASSERT_EQ(run(common + file("plain") + " --no-crf", &log), 0) << log;
  EXPECT_FALSE(fs::exists(file("plain/disparity_crf.pfm")));
  ASSERT_EQ(run(common + file("crf") + " --crf-iterations 2 --crf-sigma-loc 3", &log), 0) << log;
  EXPECT_NE(log.find("CRF (CPU reference): 2 mean-field iterations"), std::string::npos) << log;
  const cv::Mat disparity = io::read_pfm(file("crf/disparity_crf.pfm"));
  const cv::Mat valid = io::read_image_unchanged(file("crf/valid.png"));
  const cv::Mat confidence = io::read_image_unchanged(file("crf/confidence.png"));
  ASSERT_EQ(disparity.size(), cv::Size(kWidth, kHeight));
  ASSERT_EQ(valid.size(), cv::Size(kWidth, kHeight));
  EXPECT_EQ(confidence.type(), CV_8UC1);
  EXPECT_EQ(confidence.size(), cv::Size(kWidth, kHeight));
  int certain_at_edge = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      // A disparity beyond x leaves the right image: excluded where the pixel keeps its
      // unary, open to a pixel without one (failed inverse matching).
      const float d = disparity.at<float>(y, x);
      const bool keeps_unary = valid.at<std::uint8_t>(y, x) != 0;
      ASSERT_TRUE(d >= 0.0f && d <= (keeps_unary ? static_cast<float>(std::min(x, 5)) : 5.0f))
          << x << "," << y << ": " << d << (keeps_unary ? "" : " (no unary)");
      if (x == 0 && keeps_unary) {
        EXPECT_EQ(confidence.at<std::uint8_t>(y, x), 255) << y;  // only d = 0 is possible, entropy 0
        ++certain_at_edge;
      }
    }
  EXPECT_GT(certain_at_edge, 0);
  EXPECT_EQ(io::read_image_unchanged(file("crf/preview_crf.png")).type(), CV_8UC3);
  // The Vulkan evaluation path runs the CRF on its device too, the right view's as well.
  std::string device_command = common + file("crf_vulkan") + " --crf --crf-iterations 2 --crf-sigma-loc 3 --crf-lrc";
  device_command.replace(device_command.find(" --path cpu"), std::string(" --path cpu").size(), " --device lavapipe");
  ASSERT_EQ(run(device_command, &log), 0) << log;
  EXPECT_NE(log.find("CRF (vulkan): 2 mean-field iterations"), std::string::npos) << log;
  EXPECT_EQ(io::read_pfm(file("crf_vulkan/disparity_crf.pfm")).size(), cv::Size(kWidth, kHeight));
  EXPECT_EQ(io::read_pfm(file("crf_vulkan/disparity_crf_lrc.pfm")).size(), cv::Size(kWidth, kHeight));
}

TEST_F(MatchCommand, StereoCrfLeftRightCheckKeepsOnlyConfirmedCrfDisparities) {
  std::string log;
  ASSERT_EQ(run("stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") +
                    " --path cpu --no-volume --max-disparity 5 --crf-iterations 2 --crf-sigma-loc 3 --crf-lrc --out " +
                    file("lrc"),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("of the CRF's disparities confirmed by the right view's CRF"), std::string::npos) << log;
  const cv::Mat crf = io::read_pfm(file("lrc/disparity_crf.pfm")), checked = io::read_pfm(file("lrc/disparity_crf_lrc.pfm"));
  ASSERT_EQ(checked.size(), crf.size());
  int kept = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const float d = checked.at<float>(y, x);
      if (std::isnan(d)) continue;
      ++kept;
      ASSERT_EQ(d, crf.at<float>(y, x)) << x << "," << y << ": the check keeps or removes, never changes";
    }
  EXPECT_GT(kept, 0);
  // Without it, no such file; without the CRF, a usage error.
  ASSERT_EQ(run("stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") +
                    " --path cpu --no-volume --max-disparity 5 --crf-iterations 1 --out " + file("nolrc"),
                &log),
            0)
      << log;
  EXPECT_FALSE(fs::exists(file("nolrc/disparity_crf_lrc.pfm")));
  EXPECT_EQ(run("stereo " + file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") +
                    " --no-crf --crf-lrc --out " + file("bad_lrc"),
                &log),
            2);
  EXPECT_NE(log.find("--crf-lrc checks the CRF's result: it needs the CRF on"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(file("bad_lrc")));
}

TEST_F(MatchCommand, BadInputFailsClearlyAndWritesNothing) {
  std::string log;
  EXPECT_EQ(run("stereo " + file("missing.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                    file("bad"),
                &log),
            1);
  EXPECT_NE(log.find("missing.png: no such file"), std::string::npos) << log;
  cv::imwrite(file("small.png"), cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(7)));
  EXPECT_EQ(run("stereo " + file("left.png") + " " + file("small.png") + " --model " + file("model.mbm") + " --out " +
                    file("bad"),
                &log),
            1);
  EXPECT_NE(log.find("small.png is 10x10"), std::string::npos) << log;
  std::ofstream(file("broken.mbm")) << "not a model";
  EXPECT_EQ(run("stereo " + file("left.png") + " " + file("right.png") + " --model " + file("broken.mbm") + " --out " +
                    file("bad"),
                &log),
            1);
  EXPECT_NE(log.find("broken.mbm"), std::string::npos) << log;
  EXPECT_EQ(run("stereo " + file("left.png") + " --model " + file("model.mbm") + " --out " + file("bad"), &log), 2);
  EXPECT_NE(log.find("missing RIGHT"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(file("bad/cost.npy")));
}

TEST_F(MatchCommand, AnUnknownChoiceIsAUsageErrorListingTheChoices) {
  const std::string pair = file("left.png") + " " + file("right.png") + " --model " + file("model.mbm") + " --out " +
                           file("bad") + " --path reference";
  std::string log;
  EXPECT_EQ(run("stereo " + pair + " --volume-dtype float64", &log), 2);
  EXPECT_NE(log.find("stereo: --volume-dtype is float32 or float16, got 'float64'"), std::string::npos) << log;
  EXPECT_EQ(run("stereo " + pair + " --crf-planarity maybe", &log), 2);
  EXPECT_NE(log.find("stereo: --crf-planarity is off or on, got 'maybe'"), std::string::npos) << log;
  EXPECT_EQ(run("train --mode stereo --data " + file("none") + " --out " + file("bad.mbm") + " --rect-placement middle",
                &log),
            2);
  EXPECT_NE(log.find("train: --rect-placement is corner or centred, got 'middle'"), std::string::npos) << log;
  EXPECT_EQ(run("train --mode stereo --data " + file("none") + " --out " + file("bad.mbm") + " --rect-sizes log", &log), 2);
  EXPECT_NE(log.find("train: --rect-sizes is uniform or octaves, got 'log'"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(file("bad/cost.npy")));
  EXPECT_FALSE(fs::exists(file("bad.mbm")));
}

}  // namespace
}  // namespace matchboost
