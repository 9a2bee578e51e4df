// End to end: `matchboost eval` on small generated datasets (stereo, flow, change) with a
// seeded random model and the baselines, and `matchboost stereo --scale --truth`, run as
// a user runs them.

#include "cli_fixtures.hpp"
#include "host/io/pfm.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

namespace matchboost {
namespace {

class EvalCommand : public testing::TempFolderTest {
 protected:
  static constexpr int kWidth = 64, kHeight = 40, kShift = 4;

  void SetUp() override { testing::write_cli_datasets(folder(), kWidth, kHeight, kShift, 30); }

  int run(const std::string& arguments, std::string* output) const {
    return testing::run_matchboost(arguments, file("log.txt"), output);
  }

  // The value of `key` in the JSON line of (pair, method).
  static double json_value(const std::string& lines, const std::string& pair, const std::string& method, const std::string& key) {
    std::istringstream in(lines);
    for (std::string line; std::getline(in, line);) {
      if (line.find("\"pair\":\"" + pair + "\",\"method\":\"" + method + "\"") == std::string::npos) continue;
      std::smatch m;
      if (std::regex_search(line, m, std::regex("\"" + key + "\":([-0-9.e+]+)"))) return std::stod(m[1]);
    }
    ADD_FAILURE() << "no " << key << " for " << pair << "/" << method << " in\n" << lines;
    return -1.0;
  }

  static std::string contents(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

TEST_F(EvalCommand, StereoRowsForModelAndBaselinesWithJson) {
  std::string log;
  ASSERT_EQ(run("eval --mode stereo --data " + file("stereo") + " --model " + file("model.mbm") +
                    " --path cpu --baselines --json " + file("stereo.jsonl"),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("eval: [1/1] bull (middlebury2001, 64x40)"), std::string::npos) << log;
  EXPECT_TRUE(std::regex_search(log, std::regex("\nmean +sgbm ")));
  const std::string json = contents(file("stereo.jsonl"));
  // A constant 4 px shift of a texture: SGBM gets nearly every pixel within 2 px.
  EXPECT_LT(json_value(json, "bull", "sgbm", "bad2_all"), 0.1);
  EXPECT_LT(json_value(json, "bull", "census_sgm", "bad2_all"), 0.1);
  const double model_bad2 = json_value(json, "bull", "model", "bad2_all");
  EXPECT_GE(model_bad2, 0.0);
  EXPECT_LE(model_bad2, 1.0);
  EXPECT_NE(json.find("\"summary\":\"mean\",\"method\":\"bm\""), std::string::npos) << json;
  // Middlebury 2001 has neither mask.
  EXPECT_NE(json.find("\"bad2_noc\":null"), std::string::npos);
  EXPECT_NE(json.find("\"bad2_disc\":null"), std::string::npos);
}

TEST_F(EvalCommand, FlowAndChangeWithBaselines) {
  std::string log;
  ASSERT_EQ(run("eval --mode flow --data " + file("flow") + " --model " + file("model.mbm") +
                    " --path cpu --baselines --flow-range 4 --crf --crf-iterations 2 --json " + file("flow.jsonl"),
                &log),
            0)
      << log;
  const std::string flow = contents(file("flow.jsonl"));
  EXPECT_LT(json_value(flow, "Shift", "dis", "epe_all"), 1.0);
  EXPECT_GE(json_value(flow, "Shift", "model", "epe_all"), 0.0);
  EXPECT_GE(json_value(flow, "Shift", "model_crf", "epe_all"), 0.0);
  EXPECT_EQ(run("eval --mode flow --data " + file("flow") + " --model " + file("model.mbm") + " --crf --crf-planarity on", &log), 2);
  EXPECT_NE(log.find("local planes are for stereo disparities, not flow vectors"), std::string::npos) << log;

  EXPECT_EQ(run("eval --mode change --data " + file("change/eval") + " --model " + file("model.mbm") + " --path cpu --baselines",
                &log),
            2);
  EXPECT_NE(log.find("needs --baseline-train DIR"), std::string::npos) << log;
  ASSERT_EQ(run("eval --mode change --data " + file("change/eval") + " --model " + file("model.mbm") +
                    " --path cpu --baselines --baseline-train " + file("change/train") + " --json " + file("change.jsonl"),
                &log),
            0)
      << log;
  const std::string change = contents(file("change.jsonl"));
  // A white square on texture: the trained colour-difference threshold separates it exactly.
  EXPECT_DOUBLE_EQ(json_value(change, "eval_p", "absdiff", "mean_recall"), 1.0);
  EXPECT_DOUBLE_EQ(json_value(change, "eval_p", "absdiff", "f1_change"), 1.0);
  EXPECT_DOUBLE_EQ(json_value(change, "eval_p", "absdiff", "kappa"), 1.0);
  // Change-vector analysis needs no training: the frames differ only in the square.
  EXPECT_DOUBLE_EQ(json_value(change, "eval_p", "cva_otsu", "iou_change"), 1.0);
  EXPECT_NE(change.find("\"summary\":\"pooled\",\"method\":\"model\""), std::string::npos) << change;
}

TEST_F(EvalCommand, BadInputIsNamed) {
  std::string log;
  EXPECT_EQ(run("eval --mode stereo --data " + file("nowhere") + " --model " + file("model.mbm"), &log), 1);
  EXPECT_NE(log.find("nowhere: no such folder"), std::string::npos) << log;
  EXPECT_EQ(run("eval --mode stereo --data " + file("flow") + " --model " + file("model.mbm"), &log), 1);
  EXPECT_NE(log.find("holds no stereo pairs"), std::string::npos) << log;
  EXPECT_EQ(run("eval --mode depth --data " + file("stereo") + " --model " + file("model.mbm"), &log), 2);
  EXPECT_NE(log.find("--mode is stereo, flow or change"), std::string::npos) << log;
}

TEST_F(EvalCommand, StereoScaleAndTruthPrintTheSameRows) {
  std::string log;
  // Ground truth at full size in pixels x 8 (--truth-scale 8); matched at half size.
  ASSERT_EQ(run("stereo " + file("stereo/bull/left.png") + " " + file("stereo/bull/right.png") + " --model " +
                    file("model.mbm") + " --out " + file("out") + " --path cpu --scale 0.5 --max-disparity 7 --truth " +
                    file("stereo/bull/ground.png") + " --truth-scale 8",
                &log),
            0)
      << log;
  EXPECT_EQ(io::read_pfm(file("out/disparity.pfm")).size(), cv::Size(kWidth / 2, kHeight / 2));
  for (const char* method : {"model ", "model_lrc ", "model_sgm ", "model_crf ", "census_sgm ", "sgbm ", "bm "})
    EXPECT_TRUE(std::regex_search(log, std::regex(std::string("\nleft +") + method))) << method << "\n" << log;
  EXPECT_NE(log.find("(32x20;"), std::string::npos) << log;
  // One truth image without masks: the columns of the masked regions are left out.
  EXPECT_NE(log.find(" bad2_all%"), std::string::npos) << log;
  EXPECT_EQ(log.find("_noc%"), std::string::npos) << log;
  EXPECT_EQ(log.find("_disc%"), std::string::npos) << log;
  EXPECT_EQ(run("stereo " + file("stereo/bull/left.png") + " " + file("stereo/bull/right.png") + " --model " +
                    file("model.mbm") + " --out " + file("out2") + " --path cpu --truth " + file("flow/Shift/frame10.png"),
                &log),
            1);
  EXPECT_NE(log.find("frame10.png: a colour label image whose channels differ"), std::string::npos) << log;
}

// --score-full-size: matched at half size, scored at the stored size. Census through the
// model's SGM (fusion 0) finds the half-size shift of 2 px, which scores right only when
// brought back to 4 px: a bad-1 near 0 says it was.
TEST_F(EvalCommand, StereoScoredAtFullSizeAfterMatchingAtHalf) {
  std::string log;
  ASSERT_EQ(run("eval --mode stereo --data " + file("stereo") + " --model " + file("model.mbm") +
                    " --path cpu --no-crf --sgm-fusion 0 --scale 0.5 --score-full-size --baselines --json " + file("s.jsonl"),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("eval: [1/1] bull (middlebury2001, 64x40)"), std::string::npos) << log;
  const std::string json = contents(file("s.jsonl"));
  EXPECT_LT(json_value(json, "bull", "model_sgm", "bad1_all"), 0.15);
  EXPECT_LT(json_value(json, "bull", "census_sgm", "bad1_all"), 0.15);  // at full size: its own
  EXPECT_EQ(run("eval --mode flow --data " + file("flow") + " --model " + file("model.mbm") + " --score-full-size", &log), 2);
  EXPECT_NE(log.find("eval: --score-full-size is for --mode stereo"), std::string::npos) << log;
}

}  // namespace
}  // namespace matchboost
