// End to end: training without ground truth (`matchboost train --unlabelled`) and the
// labels it learns from (`matchboost pseudo-labels`), run as a user runs them on a small
// shifted scene.

#include "cli_fixtures.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace matchboost {
namespace {

namespace fs = std::filesystem;

class SelfSupervisedCommands : public testing::TempFolderTest {
 protected:
  static constexpr int kWidth = 64, kHeight = 48, kShift = 4;

  void SetUp() override {
    testing::write_cli_datasets(folder(), kWidth, kHeight, kShift, 10);
    // The rig's recording: the same pair as a left/right folder, beside a ground.png that
    // is not an image (a Middlebury 2001 folder by its names), which training must not read.
    for (const char* frame : {"rig/a", "rig/b"}) {
      fs::create_directories(folder() / frame);
      fs::copy_file(file("stereo/bull/left.png"), folder() / frame / "left.png");
      fs::copy_file(file("stereo/bull/right.png"), folder() / frame / "right.png");
    }
    std::ofstream(folder() / "rig/b/ground.png") << "not an image";
  }

  int run(const std::string& arguments, std::string* output) const {
    return testing::run_matchboost(arguments, file("log.txt"), output);
  }

  static std::string contents(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

TEST_F(SelfSupervisedCommands, PseudoLabelsAreScoredWhereTheTruthIs) {
  std::string log;
  ASSERT_EQ(run("pseudo-labels --data " + file("stereo") + " --pseudo-max-disparity 12 --out " + file("labels"), &log), 0) << log;
  // Census + SGM on a shifted texture: half the consistent pixels kept, none wrong.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("\nbull +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+)"))) << log;
  EXPECT_GT(std::stod(m[1]), 80.0);  // pass the left-right check
  EXPECT_NEAR(std::stod(m[2]), std::stod(m[1]) / 2, 2.0);
  EXPECT_EQ(std::stod(m[5]), 0.0);  // wrong by > 3 px
  EXPECT_NE(log.find("over the 1 pairs with truth"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(folder() / "labels" / "bull.png"));

  // A model teaches instead: its cost fused with census through the model's SGM.
  ASSERT_EQ(run("pseudo-labels --data " + file("stereo") + " --pseudo-max-disparity 12 --pseudo-teacher " + file("model.mbm"),
                &log),
            0)
      << log;
  EXPECT_NE(log.find("model.mbm fused 0.75 with census 9x7 + SGM (P1 40, P2 480), pkr, top 50 %, d <= 12"),
            std::string::npos)
      << log;
  EXPECT_TRUE(std::regex_search(log, std::regex("\nbull +[0-9.]+ +[1-9][0-9.]* "))) << log;  // some pixels labelled

  EXPECT_EQ(run("pseudo-labels --data " + file("stereo") + " --pseudo-confidence pkrn", &log), 2);
  EXPECT_NE(log.find("--pseudo-confidence is pkr or lrd, got 'pkrn'"), std::string::npos) << log;
}

TEST_F(SelfSupervisedCommands, TrainOnUnlabelledPairsNeverReadsTheirTruth) {
  const std::string train = "train --mode stereo --rounds 3 --dimensions 4 --rectangles 10 --words 8 "
                            "--samples-per-image 100 --pseudo-max-disparity 12 --out " + file("rig.mbm");
  std::string log;
  ASSERT_EQ(run(train + " --unlabelled " + file("rig"), &log), 0) << log;
  EXPECT_NE(log.find("0 stereo pairs with ground truth from -, 2 pseudo-labelled from"), std::string::npos) << log;
  EXPECT_TRUE(std::regex_search(log, std::regex("pseudo-labels a +[1-9][0-9.]* % of pixels"))) << log;
  // The model records what it learned from.
  EXPECT_NE(contents(file("rig.mbm")).find("pseudo-labelled by census 9x7 + SGM (P1 10, P2 120), pkr, top 50 %"),
            std::string::npos);

  EXPECT_EQ(run("train --mode flow --unlabelled " + file("rig") + " --out " + file("f.mbm"), &log), 2);
  EXPECT_NE(log.find("train: --unlabelled is for --mode stereo"), std::string::npos) << log;
  EXPECT_EQ(run("train --mode stereo --data " + file("stereo") + " --pseudo-teacher " + file("model.mbm") + " --out " +
                    file("f.mbm"),
                &log),
            2);
  EXPECT_NE(log.find("train: --pseudo-teacher needs --unlabelled DIRS"), std::string::npos) << log;
  EXPECT_EQ(run("train --mode stereo --out " + file("f.mbm"), &log), 2);
  EXPECT_NE(log.find("train: --data DIRS or --unlabelled DIRS is required"), std::string::npos) << log;
}

}  // namespace
}  // namespace matchboost
