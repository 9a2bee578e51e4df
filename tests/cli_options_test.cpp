// Every combination of matching command x mode x option family that the README and
// `--help` promise, run as a user runs it: `stereo`, `flow`, `change`, `batch` (each
// mode) and `eval` (each mode), each with the path, regularisation, range, output and
// scale options, and the files or table rows each must give.

#include "cli_fixtures.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace matchboost {
namespace {

namespace fs = std::filesystem;

// A command line (with the mode's pair and model added) and what it must give: the exit
// status and, for a success, the output files (single pair and batch) or the methods of
// the table's rows (eval).
struct Case {
  std::string options;
  int exit_status = 0;
  std::set<std::string> expected;  // files, or eval's methods
  std::string message = "";        // in the output of a failure
};

const std::set<std::string> kStereo = {"cost.npy", "cost.json", "disparity.pfm", "disparity.png", "valid.png",
                                       "preview.png"};
const std::set<std::string> kStereoCrf = {"disparity_crf.pfm", "confidence.png", "preview_crf.png"};
const std::set<std::string> kStereoSgm = {"disparity_sgm.pfm", "preview_sgm.png"};
const std::set<std::string> kFlow = {"cost.npy", "cost.json", "flow.flo", "valid.png", "preview.png"};
const std::set<std::string> kFlowCrf = {"flow_crf.flo", "preview_crf.png"};
// Flow refined to full size (the default): the learned flow as the coarse one.
const std::set<std::string> kFlowRefined = {"cost.npy",       "cost.json", "flow_coarse.flo", "valid_coarse.png",
                                            "preview_coarse.png", "flow.flo", "flow.png",     "preview.png"};
const std::set<std::string> kFlowRefinedCrf = {"flow_crf_coarse.flo", "preview_crf_coarse.png"};
// Fused with DIS (the default with the refinement): the learned flow refined beside it.
const std::set<std::string> kFlowDisFused = {"flow_learned.flo", "preview_learned.png", "fusion_choice.png"};
const std::set<std::string> kChange = {"cost.npy", "cost.json", "change.png", "change_mask.png", "preview.png"};

std::set<std::string> operator+(std::set<std::string> a, const std::set<std::string>& b) {
  a.insert(b.begin(), b.end());
  return a;
}
std::set<std::string> without(std::set<std::string> a, const std::string& name) {
  a.erase(name);
  return a;
}

// The option families every matching command takes, for `mode`, with the files a pair
// gets (the regularisation's default included). `change` itself has only the CRF's
// options; batch --mode change has every mode's and refuses the other modes' ones.
std::vector<Case> file_cases(const std::string& mode, bool crf_options = true) {
  const std::set<std::string> plain = mode == "stereo" ? kStereo : mode == "flow" ? kFlow : kChange;
  const std::set<std::string> by_default = mode == "stereo" ? plain + kStereoCrf + kStereoSgm
                                           : mode == "flow"  ? kFlowRefined + kFlowDisFused
                                                             : plain;
  const std::string range = mode == "stereo" ? " --min-disparity -1 --max-disparity 4"  // beside the base's 0..6
                            : mode == "flow" ? " --flow-range 2 --flow-stride 2"
                                             : "";
  std::vector<Case> cases = {
      {"", 0, by_default},
      {" --path reference", 0, by_default},
      {" --path cpu", 0, by_default},
      {" --device lavapipe", 0, by_default},
      {" --path vulkan", 0, by_default},
      {" --path cpu --device lavapipe", 2, {}, "the cpu path runs on the CPU"},
      {" --volume-dtype float16", 0, by_default},
      {" --no-volume", 0, without(by_default, "cost.npy")},
      {" --scale 0.75", 0, by_default},
  };
  if (!range.empty()) cases.push_back({range, 0, by_default});
  if (crf_options) cases.push_back({" --no-crf", 0, mode == "stereo" ? plain + kStereoSgm : by_default});
  if (mode == "stereo") {
    cases.push_back({" --crf-lrc", 0, by_default + std::set<std::string>{"disparity_crf_lrc.pfm"}});
    cases.push_back({" --crf-planarity on --crf-weight 3 --crf-iterations 1", 0, by_default});
    cases.push_back({" --no-crf --crf-lrc", 2, {}, "--crf-lrc checks the CRF's result"});
    cases.push_back({" --no-sgm", 0, plain + kStereoCrf});
    cases.push_back({" --no-crf --no-sgm", 0, plain});
    cases.push_back({" --sgm-p1 20 --sgm-p2 200 --sgm-fusion 1", 0, by_default});
    cases.push_back({" --sgm-fusion 1.5", 2, {}, "--sgm-fusion must lie in [0, 1]"});
    cases.push_back({" --sgm --no-sgm", 2, {}, "--sgm and --no-sgm exclude each other"});
  }
  if (mode == "flow") {
    cases.push_back({" --crf --crf-iterations 1", 0, by_default + kFlowRefinedCrf});
    cases.push_back({" --no-refine", 0, plain});
    cases.push_back({" --no-refine --crf --crf-iterations 1", 0, plain + kFlowCrf});
    cases.push_back({" --refine --scale 0.5", 0, by_default});
    cases.push_back({" --no-dis-fusion", 0, kFlowRefined});
    cases.push_back({" --dis-fusion --no-dis-fusion", 2, {}, "--dis-fusion and --no-dis-fusion exclude each other"});
    cases.push_back({" --dis-fusion --no-refine", 2, {}, "--dis-fusion fuses the refined flow: it needs the refinement"});
    cases.push_back({" --refine --no-refine", 2, {}, "--refine and --no-refine exclude each other"});
    cases.push_back({" --flow-fusion 1 --crf --crf-iterations 1", 0, by_default + kFlowRefinedCrf});
    cases.push_back({" --flow-fusion 0 --no-refine", 0, plain});
    cases.push_back({" --flow-fusion 1.5", 2, {}, "--flow-fusion must lie in [0, 1]"});
    cases.push_back({" --refine-smoothness 20 --refine-iterations 5", 0, by_default});
    cases.push_back({" --refine-iterations 0", 2, {}, "--refine-iterations must be at least 1"});
    cases.push_back({" --refine-smoothness 0", 2, {}, "--refine-smoothness must be positive"});
    cases.push_back({" --crf --crf-lrc", 2, {}, "--crf-lrc is a stereo check"});
    cases.push_back({" --crf --crf-planarity on", 2, {}, "local planes are for stereo"});
    cases.push_back({" --no-sgm", 0, by_default});
    cases.push_back({" --sgm --sgm-p1 10 --sgm-p2 120 --crf --crf-iterations 1", 0, by_default + kFlowRefinedCrf});
    cases.push_back({" --sgm-p1 50 --sgm-p2 40", 2, {}, "the SGM penalties need 0 <= --sgm-p1 <= --sgm-p2 <= 7936"});
  }
  if (mode == "change") {
    cases.push_back({" --crf --crf-iterations 1", 0, by_default + std::set<std::string>{"change_crf.png", "change_crf_mask.png"}});
    cases.push_back({" --crf --crf-planarity on", 2, {}, "local planes are for stereo disparities, not change"});
  }
  if (mode == "change" && crf_options) cases.push_back({" --sgm", 2, {}, "--sgm is for stereo and flow"});
  if (mode == "change" && crf_options) cases.push_back({" --refine", 2, {}, "--refine is for --mode flow"});
  if (mode == "change" && crf_options) cases.push_back({" --flow-fusion 0.5", 2, {}, "--flow-fusion is for --mode flow"});
  if (mode == "change" && crf_options) cases.push_back({" --dis-fusion", 2, {}, "--dis-fusion is for --mode flow"});
  return cases;
}

class CliOptions : public testing::TempFolderTest {
 protected:
  void SetUp() override { testing::write_cli_datasets(folder(), kWidth, kHeight, 3, 20); }

  // The pair of each mode's dataset, as `stereo|flow|change` take it, with the model and,
  // for stereo, a range that fits the images (the default 63 is wider).
  std::string pair_and_model(const std::string& mode) const {
    return pair(mode) + " --model " + file("model.mbm") + (mode == "stereo" ? " --max-disparity 6" : "");
  }
  std::string pair(const std::string& mode) const {
    if (mode == "stereo") return file("stereo/bull/left.png") + " " + file("stereo/bull/right.png");
    if (mode == "flow") return file("flow/Shift/frame10.png") + " " + file("flow/Shift/frame11.png");
    return file("change/eval/A/p.png") + " " + file("change/eval/B/p.png");
  }
  std::string dataset(const std::string& mode) const {
    return mode == "change" ? file("change/eval") : file(mode);
  }

  int run(const std::string& arguments, std::string* output) const {
    return testing::run_matchboost(arguments, file("log.txt"), output);
  }

  static std::set<std::string> files_in(const fs::path& dir) {
    std::set<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
  }

  // Runs `command` for each case; `check(c, out, log)` judges a success.
  template <typename Check>
  void run_cases(const std::string& command, const std::vector<Case>& cases, const Check& check) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const Case& c = cases[i];
      const std::string out = file("out" + std::to_string(next_++));
      SCOPED_TRACE(command + c.options);
      std::string log;
      ASSERT_EQ(run(command + c.options + " --out " + out, &log), c.exit_status) << log;
      if (c.exit_status != 0) {
        EXPECT_NE(log.find(c.message), std::string::npos) << log;
        EXPECT_FALSE(fs::exists(fs::path(out) / "cost.npy"));
        continue;
      }
      check(c, out, log);
    }
  }

  static constexpr int kWidth = 40, kHeight = 28;
  int next_ = 0;
};

TEST_F(CliOptions, SinglePairCommandsInEveryMode) {
  for (const std::string mode : {"stereo", "flow", "change"})
    run_cases(mode + " " + pair_and_model(mode), file_cases(mode, mode != "change"),
              [&](const Case& c, const std::string& out, const std::string& log) {
                EXPECT_EQ(files_in(out), c.expected) << log;
                EXPECT_NE(log.find(mode + ": path "), std::string::npos) << log;  // what runs, and why
              });
}

TEST_F(CliOptions, BatchInEveryModeWritesWhatTheSinglePairCommandWrites) {
  for (const std::string mode : {"stereo", "flow", "change"}) {
    std::ofstream(file(mode + ".txt")) << pair(mode) << " p\n";
    run_cases("batch --manifest " + file(mode + ".txt") + " --mode " + mode + " --model " + file("model.mbm") +
                  (mode == "stereo" ? " --max-disparity 6" : ""),
              file_cases(mode), [&](const Case& c, const std::string& out, const std::string& log) {
                EXPECT_EQ(files_in(fs::path(out) / "p"), c.expected + std::set<std::string>{"done.json"}) << log;
              });
  }
}

// The methods of eval's rows for pair `pair`.
std::set<std::string> methods_of(const std::string& log, const std::string& pair) {
  std::set<std::string> methods;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string first, second;
    if (words >> first >> second && first == pair) methods.insert(second);
  }
  return methods;
}

TEST_F(CliOptions, EvalInEveryMode) {
  struct EvalCase {
    std::string mode, options, pair;
    int exit_status;
    std::set<std::string> methods;
    std::string message = "";
  };
  const std::set<std::string> stereo = {"model", "model_lrc", "model_crf", "model_sgm"};
  const std::string train = " --baseline-train " + file("change/train");
  const std::vector<EvalCase> cases = {
      {"stereo", "", "bull", 0, stereo},
      {"stereo", " --path reference", "bull", 0, stereo},
      {"stereo", " --device lavapipe", "bull", 0, stereo},
      {"stereo", " --no-crf", "bull", 0, {"model", "model_lrc", "model_sgm"}},
      {"stereo", " --no-crf --no-sgm", "bull", 0, {"model", "model_lrc"}},
      {"stereo", " --crf-lrc", "bull", 0, stereo + std::set<std::string>{"model_crf_lrc"}},
      {"stereo", " --crf-planarity on --crf-iterations 1", "bull", 0, stereo + std::set<std::string>{"model_crf_flat"}},
      {"stereo", " --baselines --max-disparity 12 --scale 0.75", "bull", 0, stereo + std::set<std::string>{"census_sgm", "sgbm", "bm"}},
      {"stereo", " --path cpu --device 0", "bull", 2, {}, "the cpu path runs on the CPU"},
      {"stereo", " --no-crf --sgm-p1 20 --sgm-p2 200 --sgm-fusion 0.5", "bull", 0, {"model", "model_lrc", "model_sgm"}},
      {"stereo", " --sgm-fusion 2", "bull", 2, {}, "--sgm-fusion must lie in [0, 1]"},
      {"flow", "", "Shift", 0, {"model", "model_refined", "model_dis_fused"}},
      {"flow", " --path reference --flow-range 2", "Shift", 0, {"model", "model_refined", "model_dis_fused"}},
      {"flow", " --device lavapipe --flow-range 2", "Shift", 0, {"model", "model_refined", "model_dis_fused"}},
      {"flow", " --no-dis-fusion --flow-range 2", "Shift", 0, {"model", "model_refined"}},
      {"flow", " --crf --crf-iterations 1 --flow-range 2", "Shift", 0, {"model", "model_crf", "model_refined", "model_dis_fused"}},
      {"flow", " --no-refine --crf --crf-iterations 1 --flow-range 2", "Shift", 0, {"model", "model_crf"}},
      {"flow", " --baselines --scale 0.75 --flow-range 2", "Shift", 0,
       {"model", "model_refined", "model_dis_fused", "dis", "farneback"}},
      {"flow", " --baselines --dis-preset fast --no-refine", "Shift", 0, {"model", "dis_fast", "farneback"}},
      {"flow", " --crf --crf-lrc", "Shift", 2, {}, "--crf-lrc is a stereo check"},
      {"flow", " --no-sgm --flow-range 2", "Shift", 0, {"model", "model_refined", "model_dis_fused"}},
      {"flow", " --sgm-fusion 0.5", "Shift", 2, {}, "--sgm-fusion is for stereo"},
      {"change", " --sgm", "eval_p", 2, {}, "--sgm is for stereo and flow"},
      {"change", "", "eval_p", 0, {"model"}},
      {"change", " --path reference", "eval_p", 0, {"model"}},
      {"change", " --device lavapipe", "eval_p", 0, {"model"}},
      {"change", " --baselines --scale 0.75" + train, "eval_p", 0, {"model", "absdiff", "cva_otsu"}},
      {"change", " --crf --crf-iterations 1", "eval_p", 0, {"model", "model_crf"}},
      {"change", " --crf --crf-weight 0", "eval_p", 2, {}, "--crf-weight must be positive"},
  };
  for (const EvalCase& c : cases) {
    SCOPED_TRACE(c.mode + c.options);
    std::string log;
    ASSERT_EQ(run("eval --mode " + c.mode + " --data " + dataset(c.mode) + " --model " + file("model.mbm") + c.options, &log),
              c.exit_status)
        << log;
    if (c.exit_status != 0) {
      EXPECT_NE(log.find(c.message), std::string::npos) << log;
      continue;
    }
    EXPECT_EQ(methods_of(log, c.pair), c.methods) << log;
    EXPECT_NE(log.find("eval: path "), std::string::npos) << log;
  }
}

}  // namespace
}  // namespace matchboost
