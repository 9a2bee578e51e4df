// The relocatable bundle (scripts/bundle.sh), made from this build and extracted from its
// tarball: at most 48 MiB, every shared library resolved inside it but the C/C++ runtime,
// and the program, `verify`, a short `stereo` and `check.sh --quick` running in an empty
// environment that names only this machine's Vulkan drivers.
#include "host/datasets/synthetic_image.hpp"
#include "host/io/image_file.hpp"
#include "host/io/pfm.hpp"

#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>

namespace matchboost {
namespace {

namespace fs = std::filesystem;

// Runs `command` under /bin/sh; its exit status and what it printed (stdout and stderr).
std::pair<int, std::string> run(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), pclose);
  if (!pipe) return {-1, "popen failed"};
  std::string output;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe.get())) output.append(buffer, n);
  const int status = pclose(pipe.release());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// This machine's Vulkan drivers, as VK_DRIVER_FILES takes them.
std::string driver_files() {
  std::string files;
  for (const char* folder : {"/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d"}) {
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(folder, error))
      if (entry.path().extension() == ".json") {
        if (!files.empty()) files += ':';
        files += entry.path().string();
      }
  }
  return files;
}

class Bundle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = std::make_unique<testing::TempFolder>("matchboost-bundle");
    const fs::path made = work_->path() / "dist";
    const auto [status, output] = run("bash " MATCHBOOST_SOURCE_DIR "/scripts/bundle.sh --build-dir " MATCHBOOST_BUILD_DIR
                                      " --out " + made.string());
    bundle_output_ = output;
    if (status != 0) return;
    for (const auto& entry : fs::directory_iterator(made))
      if (entry.path().string().ends_with(".tar.gz")) {
        const fs::path extracted = work_->path() / "extracted";
        fs::create_directories(extracted);
        if (run("tar -C " + extracted.string() + " -xzf " + entry.path().string()).first != 0) return;
        for (const auto& top : fs::directory_iterator(extracted)) root_ = top.path();
      }
  }
  static void TearDownTestSuite() { work_.reset(); }

  void SetUp() override { ASSERT_FALSE(root_.empty()) << "bundle.sh failed:\n" << bundle_output_; }

  // `arguments` run by the bundle's program in an environment of HOME and the drivers only.
  static std::pair<int, std::string> in_empty_environment(const std::string& command) {
    return run("env -i HOME=" + work_->path().string() + " VK_DRIVER_FILES=" + driver_files() + " " + command);
  }
  static std::string program() { return (root_ / "bin" / "matchboost").string(); }

  static inline std::unique_ptr<testing::TempFolder> work_;
  static inline fs::path root_;
  static inline std::string bundle_output_;
};

TEST_F(Bundle, IsAtMost48MiBAndHoldsTheProgramLibrariesModelsAndCheck) {
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root_))
    if (entry.is_regular_file() && !entry.is_symlink()) bytes += entry.file_size();
  EXPECT_LE(bytes, 48u << 20) << bytes << " bytes";
  for (const char* file : {"bin/matchboost", "check.sh", "README.txt", "lib/libvulkan.so.1", "lib/libpng16.so.16",
                           "share/matchboost/codebooks-middlebury2006.mbcb", "share/matchboost/stereo-middlebury2006.mbmodel",
                           "share/matchboost/stereo-kitti-selfsupervised.mbmodel",
                           "share/matchboost/flow-chairs-sintel-quarter.mbmodel",
                           "share/matchboost/flow-chairs-sintel-middlebury.mbmodel", "share/matchboost/change-levir-cdnet.mbmodel",
                           "share/matchboost/change-levir-cdnet-sztaki-oscd.mbmodel",
                           "share/matchboost/demo/aloeL.jpg", "share/matchboost/demo/aloeGT.png"})
    EXPECT_TRUE(fs::exists(root_ / file)) << file;
  for (const auto& entry : fs::directory_iterator(root_ / "lib"))
    EXPECT_EQ(entry.path().filename().string().find("opencv_imgcodecs"), std::string::npos) << entry.path();
}

TEST_F(Bundle, EveryLibraryResolvesInsideItButTheCAndCxxRuntime) {
  const auto [status, output] = in_empty_environment("ldd " + program());
  ASSERT_EQ(status, 0) << output;
  const std::set<std::string> runtime = {"linux-vdso.so.1", "libc.so.6",     "libm.so.6",
                                         "libstdc++.so.6",  "libgcc_s.so.1", "/lib64/ld-linux-x86-64.so.2"};
  const std::string lib = fs::canonical(root_ / "lib").string() + "/";
  std::istringstream lines(output);
  int inside = 0;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string name, arrow, path;
    fields >> name >> arrow >> path;
    EXPECT_EQ(line.find("not found"), std::string::npos) << line;
    if (runtime.count(name)) continue;
    ASSERT_EQ(arrow, "=>") << line;
    EXPECT_EQ(fs::canonical(path).string().rfind(lib, 0), 0u) << line;
    ++inside;
  }
  EXPECT_GE(inside, 10) << output;  // the loader, OpenCV's modules, libpng, libjpeg, ...
}

TEST_F(Bundle, RunsVerifyAndAShortStereoInAnEmptyEnvironment) {
  const auto [verify_status, verify_output] = in_empty_environment(program() + " verify");
  EXPECT_EQ(verify_status, 0) << verify_output;
  EXPECT_NE(verify_output.find("every stage matches the reference"), std::string::npos) << verify_output;

  const testing::TempFolder folder("matchboost-bundle-stereo");
  const auto [left, right] = synthetic_stereo_pair(64, 48, 3, 7);
  io::write_png(folder.file("left.png"), left);
  io::write_png(folder.file("right.png"), right);
  const auto [status, output] = in_empty_environment(
      program() + " stereo " + folder.file("left.png") + " " + folder.file("right.png") + " --model " +
      (root_ / "share/matchboost/stereo-middlebury2006.mbmodel").string() + " --max-disparity 7 --device lavapipe --out " +
      folder.file("out"));
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("stereo: path vulkan"), std::string::npos) << output;
  EXPECT_EQ(io::read_pfm(folder.file("out/disparity_sgm.pfm")).size(), cv::Size(64, 48));
}

TEST_F(Bundle, CheckQuickPassesEveryStepFromTheExtractedTarball) {
  const std::string report = (work_->path() / "check.jsonl").string();
  const auto [status, output] = in_empty_environment((root_ / "check.sh").string() + " --quick --out " + report);
  EXPECT_EQ(status, 0) << output;
  std::ifstream in(report);
  const std::string lines((std::istreambuf_iterator<char>(in)), {});
  for (const char* step : {"devices", "verify", "costvolume", "crf", "endtoend", "sgm", "stereo"})
    EXPECT_NE(lines.find("{\"check\":\"" + std::string(step) + "\",\"exit_status\":0,"), std::string::npos) << step << "\n"
                                                                                                            << output;
  EXPECT_EQ(lines.rfind("{\"check_run\":", 0), 0u) << lines.substr(0, 200);  // the run's header line first
  EXPECT_NE(lines.find("\"version\":\"" MATCHBOOST_VERSION "\",\"quick\":true"), std::string::npos) << lines.substr(0, 300);
  EXPECT_NE(lines.find("\"stage\":\"costvolume\""), std::string::npos);
  EXPECT_NE(lines.find("\"stump_evals_per_s\":"), std::string::npos);
  EXPECT_NE(lines.find("{\"stereo_accuracy\":\"model_sgm\""), std::string::npos);
}

}  // namespace
}  // namespace matchboost
