// verify (host/pipeline/verify.hpp): every stage passes on the test device, and each
// stage's check fails when its device result is altered, alone.

#include "host/datasets/synthetic_image.hpp"
#include "host/model/random_model.hpp"
#include "host/pipeline/verify.hpp"
#include "stack_fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace matchboost {
namespace {

class Verify : public testing::VulkanTest {
 protected:
  VerifyInput input() const {
    auto [first, second] = synthetic_stereo_pair(40, 28, 3, 1);
    const StackConfig config = testing::sampled_config(first, 8);
    model::RandomModelParams params;
    params.stumps = 50;
    return prepare_verify_input(first, second, model::random_model({config.codebooks.begin(), config.codebooks.end()}, params),
                                6, testing::vulkan());
  }
};

TEST_F(Verify, EveryStagePassesAndEachFailsWhenItsResultIsAltered) {
  const VerifyInput in = input();
  const std::vector<std::string> keys = verify_stage_keys();
  ASSERT_EQ(keys, (std::vector<std::string>{"integral", "assign", "stack", "costvolume", "fastcpu", "census", "sgm",
                                            "sgmfastcpu", "crf"}));
  std::vector<StageVerdict> streamed;
  const std::vector<StageVerdict> clean = verify_stages(in, {}, [&](const StageVerdict& v) { streamed.push_back(v); });
  ASSERT_EQ(clean.size(), keys.size());
  EXPECT_EQ(streamed.size(), clean.size());
  for (const StageVerdict& v : clean) EXPECT_TRUE(v.pass) << v.stage << ": " << v.measured;
  EXPECT_EQ(clean[3].stage, "cost volume (vulkan)");
  EXPECT_EQ(clean[3].tolerance, "exact");

  for (const std::string& key : keys) {
    SCOPED_TRACE(key);
    for (const StageVerdict& v : verify_stages(in, {key})) EXPECT_EQ(v.pass, v.key != key) << v.stage << ": " << v.measured;
  }
  const std::vector<StageVerdict> all = verify_stages(in, {keys.begin(), keys.end()});
  for (const StageVerdict& v : all) EXPECT_FALSE(v.pass) << v.stage;
  EXPECT_EQ(all[3].measured.find("1 of "), 0u) << all[3].measured;  // one flipped value, counted
}

}  // namespace
}  // namespace matchboost
