// The library's call for one pair (host/pipeline/match_pair.hpp) and the writer of its
// files (host/pipeline/pair_outputs.hpp), as a program embedding matchboost uses them.

#include "host/crf/flow_crf.hpp"
#include "host/model/random_model.hpp"
#include "host/pipeline/match_pair.hpp"
#include "host/pipeline/pair_outputs.hpp"
#include "stack_fixtures.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

namespace matchboost {
namespace {

namespace fs = std::filesystem;

class MatchPair : public testing::TempFolderTest {
 protected:
  void SetUp() override {
    left_ = testing::textured_image(kWidth, kHeight, 7);
    cv::copyMakeBorder(left_(cv::Rect(2, 0, kWidth - 2, kHeight)), right_, 0, 0, 0, 2, cv::BORDER_REFLECT);
    const StackConfig config = testing::sampled_config(left_, 8);
    model::RandomModelParams params;
    params.stumps = 30;
    model_ = model::random_model({config.codebooks.begin(), config.codebooks.end()}, params);
  }

  static constexpr int kWidth = 36, kHeight = 24;
  cv::Mat left_, right_;
  model::Model model_;
};

// A regularisation with the members `set` sets, the others off.
template <typename Set>
Regularisation with(const Set& set) {
  Regularisation r;
  set(r);
  return r;
}

TEST_F(MatchPair, StereoGivesTheVolumeItsDecisionsAndTheDefaultCrfInMemory) {
  const Matcher matcher(model_, matcher_options(choose_compute_path({ComputePath::cpu, {}})));
  const MatchSpec spec = stereo_spec(0, 5);
  const MatchResult r = match_pair(matcher, left_, right_, spec, default_regularisation(Task::stereo));
  const std::vector<float> volume = matcher.cost_volume(left_, right_, spec.candidates);
  ASSERT_EQ(r.cost.size(), static_cast<std::size_t>(kWidth * kHeight * 6));
  ASSERT_EQ(volume.size(), r.cost.size());
  EXPECT_EQ(std::memcmp(volume.data(), r.cost.data(), volume.size() * sizeof(float)), 0);  // the same bits, NaNs included
  EXPECT_EQ(r.disparity.size(), left_.size());
  EXPECT_EQ(r.disparity.type(), CV_32FC1);
  EXPECT_EQ(r.valid.type(), CV_8UC1);
  ASSERT_TRUE(r.crf.has_value());  // stereo is regularised by default
  EXPECT_EQ(r.crf->disparity.size(), left_.size());
  EXPECT_EQ(r.crf->confidence.size(), left_.size());
  EXPECT_TRUE(r.crf->left_right_checked.empty());
  EXPECT_FALSE(r.crf->on_device);
  EXPECT_GE(r.crf->iterations, 1);
  // And the fused SGM: where its left-right check holds, a disparity within the range.
  ASSERT_EQ(r.sgm_disparity.size(), left_.size());
  int checked = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const float d = r.sgm_disparity.at<float>(y, x);
      if (std::isnan(d)) continue;
      ++checked;
      EXPECT_TRUE(d >= 0.0f && d <= 5.0f) << x << "," << y << ": " << d;
    }
  EXPECT_GT(checked, kWidth * kHeight / 2);
  EXPECT_NE(r.summary().find("of pixels pass inverse matching; SGM (fused with census, "), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("; CRF (CPU reference): "), std::string::npos) << r.summary();

  // Derived from the same volume without the CRF: the same decisions.
  const MatchResult plain = derive_match_result(spec, r.cost, left_, right_, {}, nullptr);
  EXPECT_FALSE(plain.crf.has_value());
  EXPECT_TRUE(plain.sgm_disparity.empty());
  EXPECT_EQ(cv::norm(plain.disparity, r.disparity, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(plain.valid != r.valid), 0);
}

// The fused SGM on the Vulkan device: the disparities of the CPU path, NaNs where they are.
TEST_F(MatchPair, SgmOnTheVulkanDeviceGivesTheCpuPathsDisparities) {
  const Matcher matcher(model_, matcher_options(choose_compute_path({ComputePath::cpu, {}})));
  const MatchSpec spec = stereo_spec(0, 5);
  Regularisation sgm_only;
  sgm_only.sgm = FusedSgmParams{};
  const std::vector<float> volume = matcher.cost_volume(left_, right_, spec.candidates);
  const MatchResult on_cpu = derive_match_result(spec, volume, left_, right_, sgm_only, nullptr);
  testing::vulkan().take_validation_messages();
  const MatchResult on_device = derive_match_result(spec, volume, left_, right_, sgm_only, &testing::vulkan());
  EXPECT_TRUE(testing::vulkan().take_validation_messages().empty());
  EXPECT_FALSE(on_cpu.sgm_on_device);
  EXPECT_TRUE(on_device.sgm_on_device);
  ASSERT_EQ(on_device.sgm_disparity.size(), on_cpu.sgm_disparity.size());
  EXPECT_EQ(std::memcmp(on_device.sgm_disparity.data, on_cpu.sgm_disparity.data,
                        on_cpu.sgm_disparity.total() * sizeof(float)), 0);
  EXPECT_NE(on_device.summary().find("SGM (fused with census, vulkan, "), std::string::npos) << on_device.summary();
}

TEST_F(MatchPair, TheFilesWrittenAreTheFilesListed) {
  const Matcher matcher(model_, matcher_options(choose_compute_path({ComputePath::cpu, {}})));
  const struct {
    MatchSpec spec;
    Regularisation regularisation;
  } cases[] = {{stereo_spec(-1, 4), with([](Regularisation& r) { r.crf = CrfParams{}; r.left_right_check = true; r.sgm = FusedSgmParams{}; })},
               {stereo_spec(0, 3), {}},
               {flow_spec(2, 1), {}},
               {flow_spec(2, 2), with([](Regularisation& r) { r.crf = flow_crf_defaults(); })},
               {flow_spec(2, 1), default_regularisation(Task::flow)},
               {flow_spec(2, 1), with([](Regularisation& r) { r.crf = flow_crf_defaults(); r.refine = FlowRefinementParams{}; })},
               {flow_spec(2, 1), with([](Regularisation& r) { r.refine = FlowRefinementParams{}; r.dis_fusion = FlowProposalFusion{}; })},
               {change_spec(), {}}};
  int n = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(datasets::task_name(c.spec.task)) + " case " + std::to_string(n));
    const fs::path out = folder() / std::to_string(n++);
    fs::create_directories(out);
    const MatchResult r = match_pair(matcher, left_, right_, c.spec, c.regularisation);
    const OutputFiles files{io::NpyDtype::float16, true};
    write_pair_outputs(out.string(), r, files, {"l.png", "r.png", "m.mbm", "hash", ComputePath::cpu, "asked", 1.0});
    std::set<std::string> written;
    for (const fs::directory_entry& e : fs::directory_iterator(out)) written.insert(e.path().filename().string());
    const std::vector<std::string> listed = pair_output_files(c.spec.task, files, c.regularisation);
    EXPECT_EQ(written, std::set<std::string>(listed.begin(), listed.end()));
  }
}

TEST_F(MatchPair, ContradictoryRegularisationIsRefused) {
  const std::vector<float> change_cost(static_cast<std::size_t>(kWidth * kHeight), 0.0f);
  EXPECT_THROW(derive_match_result(change_spec(), change_cost, left_, right_, with([](Regularisation& r) { r.sgm = FusedSgmParams{}; }),
                                   nullptr),
               std::invalid_argument);
  const std::vector<float> stereo_cost(static_cast<std::size_t>(kWidth * kHeight * 4), 0.0f);
  EXPECT_THROW(derive_match_result(stereo_spec(0, 3), stereo_cost, left_, right_,
                                   with([](Regularisation& r) { r.left_right_check = true; }), nullptr),
               std::invalid_argument);
  EXPECT_THROW(derive_match_result(stereo_spec(0, 3), stereo_cost, left_, right_,
                                   with([](Regularisation& r) { r.refine = FlowRefinementParams{}; }), nullptr),
               std::invalid_argument);
  EXPECT_THROW(derive_match_result(stereo_spec(0, 4), stereo_cost, left_, right_, {}, nullptr), std::invalid_argument);
  Regularisation census_on_stereo;
  census_on_stereo.census_fusion = FlowCensusFusion{};
  EXPECT_THROW(derive_match_result(stereo_spec(0, 3), stereo_cost, left_, right_, census_on_stereo, nullptr),
               std::invalid_argument);
  Regularisation dis_without_refinement;
  dis_without_refinement.dis_fusion = FlowProposalFusion{};
  const std::vector<float> flow_cost(static_cast<std::size_t>(kWidth * kHeight * 9), 0.0f);
  EXPECT_THROW(derive_match_result(flow_spec(1, 1), flow_cost, left_, right_, dis_without_refinement, nullptr),
               std::invalid_argument);
  EXPECT_FALSE(default_regularisation(Task::flow).crf.has_value());
  EXPECT_TRUE(default_regularisation(Task::flow).refine.has_value());
  EXPECT_TRUE(default_regularisation(Task::flow).census_fusion.has_value());
  EXPECT_TRUE(default_regularisation(Task::flow).dis_fusion.has_value());
  EXPECT_FALSE(default_regularisation(Task::stereo).refine.has_value());
  EXPECT_FALSE(default_regularisation(Task::change).crf.has_value());
}

}  // namespace
}  // namespace matchboost
