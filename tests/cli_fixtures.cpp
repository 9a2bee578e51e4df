#include "cli_fixtures.hpp"

#include "host/io/flo.hpp"
#include "host/model/random_model.hpp"
#include "stack_fixtures.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace matchboost::testing {

namespace fs = std::filesystem;

void write_cli_datasets(const fs::path& folder, int width, int height, int shift, int stumps) {
  const auto file = [&](const std::string& name) { return (folder / name).string(); };
  const cv::Mat right = textured_image(width, height, 5);
  cv::Mat left;
  cv::copyMakeBorder(right(cv::Rect(0, 0, width - shift, height)), left, 0, 0, shift, 0, cv::BORDER_REPLICATE);
  fs::create_directories(folder / "stereo/bull");
  cv::imwrite(file("stereo/bull/left.png"), left);
  cv::imwrite(file("stereo/bull/right.png"), right);
  cv::Mat ground(height, width, CV_8UC1, cv::Scalar(8 * shift));
  ground.colRange(0, shift).setTo(0);
  cv::imwrite(file("stereo/bull/ground.png"), ground);
  fs::create_directories(folder / "flow/Shift");
  cv::imwrite(file("flow/Shift/frame10.png"), right);
  cv::imwrite(file("flow/Shift/frame11.png"), left);
  io::write_flo(file("flow/Shift/flow10.flo"), cv::Mat(height, width, CV_32FC2, cv::Scalar(shift, 0)));
  for (const char* split : {"train", "eval"}) {
    for (const char* sub : {"A", "B", "label"}) fs::create_directories(folder / "change" / split / sub);
    cv::Mat after = right.clone(), label(height, width, CV_8UC1, cv::Scalar(0));
    after(cv::Rect(10, 10, 16, 16)).setTo(cv::Scalar(255, 255, 255));
    label(cv::Rect(10, 10, 16, 16)).setTo(255);
    const std::string base = file("change/" + std::string(split));
    cv::imwrite(base + "/A/p.png", right);
    cv::imwrite(base + "/B/p.png", after);
    cv::imwrite(base + "/label/p.png", label);
  }
  model::RandomModelParams params;
  params.stumps = stumps;
  const StackConfig config = sampled_config(right, 8);
  model::save_model(file("model.mbm"), model::random_model({config.codebooks.begin(), config.codebooks.end()}, params));
}

int run_matchboost(const std::string& arguments, const fs::path& log, std::string* output) {
  const int status =
      std::system((std::string(MATCHBOOST_BINARY) + " " + arguments + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  *output = text.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace matchboost::testing
