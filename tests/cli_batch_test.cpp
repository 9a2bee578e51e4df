// End to end: `matchboost batch` on generated pairs with a small random model, run as a
// user runs it: killed (SIGKILL) and resumed, mixing good and bad pairs, and split into
// shards; and `matchboost verify` passing, and failing when a stage is perturbed.

#include "host/batch/batch_run.hpp"
#include "host/batch/manifest.hpp"
#include "host/model/random_model.hpp"
#include "stack_fixtures.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

namespace matchboost {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Every file under `root` but the logs (their timings differ from run to run), by
// relative path, with its bytes.
std::map<std::string, std::string> output_files(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(root)) {
    const std::string relative = fs::relative(e.path(), root).string();
    if (e.is_regular_file() && relative.rfind("batch-logs/", 0) != 0) files[relative] = read_text(e.path());
  }
  return files;
}

class BatchCommand : public testing::TempFolderTest {
 protected:
  static constexpr int kWidth = 41, kHeight = 27, kPairs = 6;

  void SetUp() override {
    std::string manifest = "# generated pairs\n";
    for (int i = 0; i < kPairs; ++i) {
      const cv::Mat left = testing::textured_image(kWidth, kHeight, 100u + static_cast<unsigned>(i));
      cv::Mat right;
      cv::copyMakeBorder(left(cv::Rect(2, 0, kWidth - 2, kHeight)), right, 0, 0, 0, 2, cv::BORDER_REFLECT);
      const std::string n = std::to_string(i);
      cv::imwrite(file("l" + n + ".png"), left);
      cv::imwrite(file("r" + n + ".png"), right);
      manifest += "l" + n + ".png r" + n + ".png pair" + n + "\n";
    }
    std::ofstream(file("pairs.txt")) << manifest;
    model::RandomModelParams params;
    params.stumps = 40;
    const StackConfig config = testing::sampled_config(testing::textured_image(kWidth, kHeight, 31), 8);
    model::save_model(file("model.mbm"), model::random_model({config.codebooks.begin(), config.codebooks.end()}, params));
  }

  std::string batch(const std::string& manifest, const std::string& out) const {
    return std::string(MATCHBOOST_BINARY) + " batch --manifest " + file(manifest) + " --mode stereo --model " +
           file("model.mbm") + " --out " + file(out) + " --path cpu --no-crf --no-sgm --min-disparity 0 --max-disparity 5";
  }

  // Runs a shell command line; returns its wait status, output in `output`.
  int shell(const std::string& command, std::string* output = nullptr) const {
    const std::string log = file("log.txt");
    const int status = std::system((command + " > " + log + " 2>&1").c_str());
    if (output) *output = read_text(log);
    return status;
  }
  static int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
  // The shell reports a child killed by SIGKILL as 128 + 9.
  static bool killed(int status) {
    return (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) || (WIFEXITED(status) && WEXITSTATUS(status) == 137);
  }

  // The batch of batch("pairs.txt", out) through the library in a child process that
  // SIGKILLs itself right after `pairs` pairs are recorded done; returns its wait status.
  int batch_killed_after(int pairs, const std::string& out) const {
    const pid_t child = ::fork();
    if (child == 0) {
      try {
        batch::BatchOptions options;
        options.pairs = batch::read_manifest(file("pairs.txt"));
        options.spec = stereo_spec(0, 5);
        options.model_path = file("model.mbm");
        options.out_dir = file(out);
        const PathChoice path = choose_compute_path({ComputePath::cpu, {}});  // as --path cpu (and --no-crf --no-sgm)
        options.path = path.path;
        options.path_reason = path.reason;
        std::atomic<int> done{0};
        options.on_pair_reported = [&](const batch::PairReport& r) {
          if (r.result == batch::PairResult::done && ++done >= pairs) std::raise(SIGKILL);
        };
        batch::run_batch(options);
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return status;
  }

  // Starts the command and SIGKILLs it after `delay` (or when it ends first).
  void kill_after(const std::string& command, std::chrono::milliseconds delay) const {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::execl("/bin/sh", "sh", "-c", ("exec " + command + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(delay);
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
  }
};

TEST_F(BatchCommand, KilledAndResumedEqualsAnUninterruptedRun) {
  std::string log;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(exit_code(shell(batch("pairs.txt", "full"), &log)), 0) << log;
  const auto uninterrupted = std::chrono::steady_clock::now() - start;
  const std::map<std::string, std::string> expected = output_files(file("full"));
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(kPairs * 7));  // six outputs and done.json per pair

  std::random_device seed;
  std::mt19937 random(seed());
  // Killed right after a random number of pairs is recorded done...
  const int after = std::uniform_int_distribution<int>(1, kPairs - 1)(random);
  SCOPED_TRACE("killed after " + std::to_string(after) + " pairs");
  EXPECT_TRUE(killed(batch_killed_after(after, "resumed")));
  EXPECT_LT(output_files(file("resumed")).size(), expected.size());
  // ... then by kill -9 at a random moment of the rerun, wherever it is ...
  const auto delay = std::chrono::duration_cast<std::chrono::milliseconds>(uninterrupted) *
                     std::uniform_int_distribution<int>(1, 100)(random) / 100;
  SCOPED_TRACE("then killed after " + std::to_string(delay.count()) + " ms");
  kill_after(batch("pairs.txt", "resumed"), delay);
  // ... and rerun to the end: it skips what is done and redoes the rest.
  ASSERT_EQ(exit_code(shell(batch("pairs.txt", "resumed"), &log)), 0) << log;
  EXPECT_NE(log.find("skipped: already done"), std::string::npos) << log;
  const std::map<std::string, std::string> resumed = output_files(file("resumed"));
  ASSERT_EQ(resumed.size(), expected.size());
  for (const auto& [name, bytes] : expected) {
    ASSERT_TRUE(resumed.count(name)) << name << " missing (temporary files survive if the names differ)";
    EXPECT_TRUE(resumed.at(name) == bytes) << name << " differs";
  }
  // A rerun of a finished batch does nothing but check.
  ASSERT_EQ(exit_code(shell(batch("pairs.txt", "resumed"), &log)), 0) << log;
  EXPECT_NE(log.find(std::to_string(kPairs) + " skipped"), std::string::npos) << log;
  // A damaged output makes its pair unfinished again.
  std::ofstream(file("resumed/pair3/disparity.pfm"), std::ios::app) << "x";
  ASSERT_EQ(exit_code(shell(batch("pairs.txt", "resumed"), &log)), 0) << log;
  EXPECT_NE(log.find("pair3 done"), std::string::npos) << log;
  EXPECT_TRUE(read_text(file("resumed/pair3/disparity.pfm")) == expected.at("pair3/disparity.pfm"));
}

TEST_F(BatchCommand, BadPairsAreReportedAndTheRestFinish) {
  std::ofstream(file("not-an-image.png")) << "text";
  cv::imwrite(file("small.png"), testing::textured_image(30, kHeight, 7));
  cv::imwrite(file("narrow.png"), testing::textured_image(4, kHeight, 8));
  std::ofstream(file("mixed.txt")) << "l0.png r0.png good0\n"
                                      "l1.png absent.png missing\n"
                                      "not-an-image.png r1.png unreadable\n"
                                      "l2.png small.png sizes\n"
                                      "narrow.png narrow.png narrow\n"
                                      "l3.png r3.png good1\n";
  std::string log;
  EXPECT_EQ(exit_code(shell(batch("mixed.txt", "mixed"), &log)), 4) << log;  // four pairs failed
  EXPECT_NE(log.find("line 2 (missing): failed: " + file("absent.png") + ": no such file"), std::string::npos) << log;
  EXPECT_NE(log.find("line 3 (unreadable): failed: " + file("not-an-image.png") + ": not a readable image"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("line 4 (sizes): failed: the images differ in size"), std::string::npos) << log;
  EXPECT_NE(log.find("line 5 (narrow): failed: the candidate range is wider than the 4x27 image"), std::string::npos)
      << log;
  EXPECT_TRUE(fs::exists(file("mixed/good0/done.json")));
  EXPECT_TRUE(fs::exists(file("mixed/good1/done.json")));
  for (const char* bad : {"missing", "unreadable", "sizes", "narrow"}) EXPECT_FALSE(fs::exists(file("mixed/") + bad)) << bad;
  const std::string json_log = read_text(file("mixed/batch-logs/shard-0-of-1.jsonl"));
  EXPECT_NE(json_log.find("\"name\":\"sizes\",\"result\":\"failed\",\"reason\":\"the images differ"), std::string::npos);
  EXPECT_NE(json_log.find("\"event\":\"end\",\"done\":2,\"skipped\":0,\"failed\":4"), std::string::npos) << json_log;
  // A broken manifest stops the batch before any pair, naming the line.
  std::ofstream(file("broken.txt")) << "l0.png r0.png\nonly-one-field.png\n";
  EXPECT_EQ(exit_code(shell(batch("broken.txt", "broken"), &log)), 101) << log;
  EXPECT_NE(log.find("broken.txt:2: expected FIRST SECOND [NAME]"), std::string::npos) << log;
  // So does an output folder that cannot be created.
  EXPECT_EQ(exit_code(shell(batch("mixed.txt", "not-an-image.png/out"), &log)), 101) << log;
  EXPECT_NE(log.find("not-an-image.png/out: cannot create the output folder"), std::string::npos) << log;
}

TEST_F(BatchCommand, ThreeShardsCoverTheManifestExactlyOnce) {
  std::string log;
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(exit_code(shell(batch("pairs.txt", "sharded") + " --shard " + std::to_string(k) + "/3", &log)), 0) << log;
  std::map<std::string, int> done_by;
  for (int k = 0; k < 3; ++k) {
    std::istringstream lines(read_text(file("sharded/batch-logs/shard-" + std::to_string(k) + "-of-3.jsonl")));
    for (std::string line; std::getline(lines, line);)
      if (line.find("\"result\":\"done\"") != std::string::npos) {
        const std::size_t at = line.find("\"name\":\"") + 8;
        ++done_by[line.substr(at, line.find('"', at) - at)];
      }
  }
  ASSERT_EQ(done_by.size(), static_cast<std::size_t>(kPairs));
  for (const auto& [name, times] : done_by) EXPECT_EQ(times, 1) << name;
  for (int i = 0; i < kPairs; ++i) EXPECT_TRUE(fs::exists(file("sharded/pair" + std::to_string(i) + "/done.json")));
  // The same split from a Slurm array (--array=1-3): task 2 is shard 1/3, already done.
  ASSERT_EQ(exit_code(shell("SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3 SLURM_ARRAY_TASK_MIN=1 " +
                                batch("pairs.txt", "sharded"),
                            &log)),
            0)
      << log;
  EXPECT_NE(log.find("shard 1/3 (slurm)"), std::string::npos) << log;
  EXPECT_NE(log.find("0 done, 2 skipped"), std::string::npos) << log;
}

// Two Vulkan workers on one device (two contexts, the next pairs prepared while others are
// evaluated) write what one worker writes, with the validation layer silent.
TEST_F(BatchCommand, TwoDeviceWorkersWriteWhatOneWrites) {
  std::ofstream(file("three.txt")) << "l0.png r0.png pair0\nl1.png r1.png pair1\nl2.png r2.png pair2\n";
  const std::string vulkan = std::string(MATCHBOOST_BINARY) + " batch --manifest " + file("three.txt") +
                             " --mode flow --flow-range 1 --model " + file("model.mbm") + " --validation --out ";
  std::string log;
  ASSERT_EQ(exit_code(shell(vulkan + file("one") + " --devices 0", &log)), 0) << log;
  ASSERT_EQ(exit_code(shell(vulkan + file("two") + " --devices 0,0", &log)), 0) << log;
  const std::string json_log = read_text(file("two/batch-logs/shard-0-of-1.jsonl"));
  EXPECT_NE(json_log.find("\"worker\":1"), std::string::npos) << json_log;
  EXPECT_TRUE(output_files(file("one")) == output_files(file("two")));
  // The volume, its sidecar, the coarse flow's three files, the fused flow's three, the
  // learned flow refined (and its preview), the fusion's choice and done.json per pair.
  EXPECT_EQ(output_files(file("two")).size(), 3u * 12u);
}

// --dataset: the pairs of a Middlebury-2006-style folder (ThirdSize/<scene>/view1.png,
// view5.png, disp1.png) at --scale 0.5 with the CRF, named after the scenes; each pair's
// folder holds what `matchboost stereo` writes for it, and a changed CRF setting redoes it.
TEST_F(BatchCommand, DatasetFolderWithScaleAndCrf) {
  for (int i = 0; i < 3; ++i) {
    const fs::path scene = folder() / "data" / "ThirdSize" / ("Scene" + std::to_string(i));
    fs::create_directories(scene);
    const std::string n = std::to_string(i);
    fs::copy_file(file("l" + n + ".png"), scene / "view1.png");
    fs::copy_file(file("r" + n + ".png"), scene / "view5.png");
    cv::imwrite((scene / "disp1.png").string(), cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(6)));
  }
  std::ofstream(folder() / "data" / "ThirdSize" / "Scene2" / "view5.png") << "not an image";
  const std::string options = " --mode stereo --model " + file("model.mbm") +
                              " --path cpu --max-disparity 3 --scale 0.5 --crf --crf-iterations 1";
  const std::string batch_dataset = std::string(MATCHBOOST_BINARY) + " batch --dataset " + file("data") + options;
  std::string log;
  EXPECT_EQ(exit_code(shell(batch_dataset + " --out " + file("ds"), &log)), 1) << log;  // Scene2 failed
  EXPECT_NE(log.find("pair 3 (ThirdSize_Scene2): failed: "), std::string::npos) << log;
  EXPECT_NE(log.find("not a readable image"), std::string::npos) << log;
  const std::string record = read_text(file("ds/ThirdSize_Scene0/done.json"));
  EXPECT_NE(record.find("\"scale\":0.5"), std::string::npos) << record;
  EXPECT_NE(record.find("\"crf\":{\"sigma_app\":10,\"sigma_loc\":10,\"sigma_pln\":1,\"weight\":8,\"iterations\":1"),
            std::string::npos)
      << record;
  EXPECT_NE(record.find("disparity_crf.pfm"), std::string::npos) << record;

  // The single-pair command on the same pair writes the same bytes (the sidecar names the
  // same image paths and scale).
  const fs::path scene0 = folder() / "data" / "ThirdSize" / "Scene0";
  ASSERT_EQ(exit_code(shell(std::string(MATCHBOOST_BINARY) + " stereo " + (scene0 / "view1.png").string() + " " +
                                (scene0 / "view5.png").string() + options.substr(options.find(" --model")) +
                                " --out " + file("single"),
                            &log)),
            0)
      << log;
  std::map<std::string, std::string> batch_pair = output_files(file("ds/ThirdSize_Scene0"));
  batch_pair.erase("done.json");
  EXPECT_EQ(batch_pair.size(), 11u);  // the six stereo outputs, the SGM's two and the CRF's three
  EXPECT_TRUE(batch_pair == output_files(file("single")));
  EXPECT_NE(read_text(file("single/cost.json")).find("\"shape\":[14,21,4]"), std::string::npos);  // 41x27 halved

  // Rerun: the finished pairs are skipped; another CRF weight redoes them.
  EXPECT_EQ(exit_code(shell(batch_dataset + " --out " + file("ds"), &log)), 1) << log;
  EXPECT_NE(log.find("0 done, 2 skipped, 1 failed"), std::string::npos) << log;
  EXPECT_EQ(exit_code(shell(batch_dataset + " --crf-weight 3 --out " + file("ds"), &log)), 1) << log;
  EXPECT_NE(log.find("2 done, 0 skipped, 1 failed"), std::string::npos) << log;
  EXPECT_NE(read_text(file("ds/ThirdSize_Scene0/done.json")).find("\"weight\":3"), std::string::npos);
  // The CRF's left-right check is a setting too: it redoes the pairs and adds its file.
  EXPECT_EQ(exit_code(shell(batch_dataset + " --crf-weight 3 --crf-lrc --out " + file("ds"), &log)), 1) << log;
  EXPECT_NE(log.find("2 done, 0 skipped, 1 failed"), std::string::npos) << log;
  EXPECT_NE(read_text(file("ds/ThirdSize_Scene0/done.json")).find("\"left_right_check\":true"), std::string::npos);
  EXPECT_TRUE(fs::exists(file("ds/ThirdSize_Scene0/disparity_crf_lrc.pfm")));
}

// --dataset on pairs without ground truth (what a new rig records): a raw KITTI drive
// and a folder of left.png/right.png, named after their folders.
TEST_F(BatchCommand, DatasetFolderOfPairsWithoutTruth) {
  const fs::path drive = folder() / "rig" / "drive_0001";
  fs::create_directories(drive / "image_02" / "data");
  fs::create_directories(drive / "image_03" / "data");
  fs::copy_file(file("l0.png"), drive / "image_02" / "data" / "0000000000.png");
  fs::copy_file(file("r0.png"), drive / "image_03" / "data" / "0000000000.png");
  fs::create_directories(folder() / "rig" / "bench");
  fs::copy_file(file("l1.png"), folder() / "rig" / "bench" / "left.png");
  fs::copy_file(file("r1.png"), folder() / "rig" / "bench" / "right.png");
  std::string log;
  ASSERT_EQ(exit_code(shell(std::string(MATCHBOOST_BINARY) + " batch --dataset " + file("rig") + " --mode stereo --model " +
                                file("model.mbm") + " --path cpu --no-crf --no-sgm --max-disparity 3 --out " + file("rig_out"),
                            &log)),
            0)
      << log;
  EXPECT_NE(log.find("2 done, 0 skipped, 0 failed"), std::string::npos) << log;
  for (const char* name : {"bench", "drive_0001_0000000000"})
    EXPECT_TRUE(fs::exists(folder() / "rig_out" / name / "done.json")) << name << "\n" << log;
}

// batch --mode flow --crf writes what `matchboost flow --crf` writes for the same pair
// (it stopped with "the CRF is for stereo" before).
TEST_F(BatchCommand, FlowWithTheCrfWritesWhatTheFlowCommandWrites) {
  std::ofstream(file("one.txt")) << "l0.png r0.png pair0\n";
  const std::string options = " --model " + file("model.mbm") + " --path cpu --flow-range 1 --crf --crf-iterations 1";
  std::string log;
  ASSERT_EQ(exit_code(shell(std::string(MATCHBOOST_BINARY) + " batch --manifest " + file("one.txt") + " --mode flow" +
                                options + " --out " + file("batch"),
                            &log)),
            0)
      << log;
  ASSERT_EQ(exit_code(shell(std::string(MATCHBOOST_BINARY) + " flow " + file("l0.png") + " " + file("r0.png") + options +
                                " --out " + file("single"),
                            &log)),
            0)
      << log;
  std::map<std::string, std::string> batch_pair = output_files(file("batch/pair0"));
  EXPECT_NE(read_text(file("batch/pair0/done.json")).find("flow_crf_coarse.flo"), std::string::npos);
  batch_pair.erase("done.json");
  EXPECT_EQ(batch_pair.size(), 13u);  // the eleven refined and fused flow outputs and the CRF's two
  EXPECT_TRUE(batch_pair.count("flow_crf_coarse.flo") == 1 && batch_pair.count("preview_crf_coarse.png") == 1);
  // The sidecar names the images by the manifest's paths, which are the same files.
  batch_pair.erase("cost.json");
  std::map<std::string, std::string> single = output_files(file("single"));
  single.erase("cost.json");
  EXPECT_TRUE(batch_pair == single);
  // Change with the CRF writes its regularised map beside the classifier's.
  ASSERT_EQ(exit_code(shell(std::string(MATCHBOOST_BINARY) + " batch --manifest " + file("one.txt") + " --mode change" +
                                " --model " + file("model.mbm") + " --crf --crf-iterations 1 --out " + file("change"),
                            &log)),
            0)
      << log;
  EXPECT_TRUE(fs::exists(file("change/pair0/change_crf.png")) && fs::exists(file("change/pair0/change_crf_mask.png")));
}

// The command on the test device: every stage's row and pass (each check's failure is
// tested through the library, tests/verify_test.cpp).
TEST_F(BatchCommand, VerifyPassesOnTheTestDevice) {
  const std::string verify = std::string(MATCHBOOST_BINARY) + " verify --validation --size 32x24 --words 8 --stumps 50";
  std::string log;
  ASSERT_EQ(exit_code(shell(verify, &log)), 0) << log;
  for (const char* row : {"integral images", "soft assignment", "representation stacks", "cost volume (vulkan)",
                          "cost volume (fast cpu)", "census cost (vulkan)", "sgm (vulkan)", "sgm (fast cpu)", "crf (vulkan)"}) {
    const std::size_t at = log.find(row);
    ASSERT_NE(at, std::string::npos) << row << "\n" << log;
    EXPECT_NE(log.substr(at, log.find('\n', at) - at).find(" pass"), std::string::npos) << log;
  }
  EXPECT_NE(log.find("verify: every stage matches the reference"), std::string::npos) << log;
}

}  // namespace
}  // namespace matchboost
