// The representation stack: device path against brute force and against the CPU path.

#include "host/stack/representation_stack.hpp"
#include "kernels_ref/bow_cells.hpp"
#include "stack_fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace matchboost {
namespace {

using testing::sampled_config;
using testing::textured_image;
using testing::vulkan;

// Brute force over the pixels a query covers: weights of the queried word (bags of
// words, through their cells) or fixed-point responses (average features).
BoxSumResult brute_force(const StackQuery& q, const StackIntermediates& mid, int width, int height, int cell) {
  const bool mean = q.representation == Representation::texton_mean;
  const int unit = mean ? 1 : cell;
  const int grid_w = (width + unit - 1) / unit, grid_h = (height + unit - 1) / unit;
  const int ox = q.x / unit, oy = q.y / unit;
  BoxSumResult r;
  std::int64_t sum = 0;
  for (int gy = std::max(0, oy + q.rect.y0); gy < std::min(grid_h, oy + q.rect.y1); ++gy)
    for (int gx = std::max(0, ox + q.rect.x0); gx < std::min(grid_w, ox + q.rect.x1); ++gx) {
      ++r.area;
      for (int y = gy * unit; y < std::min(height, (gy + 1) * unit); ++y)
        for (int x = gx * unit; x < std::min(width, (gx + 1) * unit); ++x) {
          const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
          if (mean) {
            sum += mid.average_values.plane(static_cast<int>(q.channel))[p];
            continue;
          }
          const SoftAssignment& a = mid.assignments[static_cast<std::size_t>(q.representation)];
          for (int j = 0; j < kNearestWords; ++j)
            if (a.words[p * kNearestWords + static_cast<std::size_t>(j)] == q.channel)
              sum += a.weights[p * kNearestWords + static_cast<std::size_t>(j)];
        }
    }
  r.sum = static_cast<std::int32_t>(sum);
  return r;
}

std::vector<StackQuery> random_queries(int width, int height, int words, std::size_t per_representation, std::uint64_t seed) {
  testing::Random random(seed);
  std::vector<StackQuery> queries;
  for (int r = 0; r < kRepresentations; ++r) {
    const bool mean = r == static_cast<int>(Representation::texton_mean);
    const int reach = mean ? 60 : 15;  // rectangles up to ~60 px either way, some over the edges
    for (std::size_t i = 0; i < per_representation; ++i) {
      StackQuery q;
      q.representation = static_cast<Representation>(r);
      q.x = static_cast<int>(random.uniform(0, width - 1));
      q.y = static_cast<int>(random.uniform(0, height - 1));
      const int x0 = static_cast<int>(random.uniform(-reach, reach)), y0 = static_cast<int>(random.uniform(-reach, reach));
      q.rect = {x0, y0, x0 + static_cast<int>(random.uniform(0, reach)), y0 + static_cast<int>(random.uniform(0, reach))};
      q.channel = static_cast<std::uint32_t>(random.uniform(0, (mean ? features::kTextonDims : words) - 1));
      queries.push_back(q);
    }
  }
  return queries;
}

class RepresentationStackTest : public testing::VulkanTest {};

// KITTI size: every representation built on the device within its limits, and every
// box sum equal to summing the pixels by hand.
TEST_F(RepresentationStackTest, KittiSizeBoxSumsEqualBruteForce) {
  const int width = 1241, height = 376, words = 8;  // few words: soft assignment dominates on lavapipe
  const cv::Mat image = textured_image(width, height, 5);
  const StackConfig config = sampled_config(image, words);
  StackIntermediates mid;
  std::vector<StageTime> times;
  RepresentationStack stack(image, config, StackPath::device, &vulkan(), &times, 0, &mid);
  EXPECT_EQ(stack.shape(Representation::sift_words).grid_width(), 311);
  EXPECT_EQ(stack.shape(Representation::sift_words).grid_height(), 94);
  EXPECT_EQ(stack.shape(Representation::texton_mean).channels, features::kTextonDims);
  const std::vector<StackQuery> queries = random_queries(width, height, words, 400, 9);
  const std::vector<BoxSumResult> sums = stack.box_sums(queries);
  for (std::size_t i = 0; i < queries.size(); ++i)
    ASSERT_EQ(sums[i], brute_force(queries[i], mid, width, height, config.cell))
        << representation_name(queries[i].representation) << " query " << i;
  std::vector<std::string> stages;
  for (const StageTime& t : times) stages.push_back(t.stage);
  for (const char* s : {"texton", "sift", "ltp", "selfsim", "assign", "integral"})
    EXPECT_NE(std::find(stages.begin(), stages.end(), s), stages.end()) << s;
}

// A lowered binding limit splits every representation across several buffers; the
// integral images still equal the reference built from the same assignments, bit for bit.
TEST_F(RepresentationStackTest, SplitAcrossBindingsMatchesReferenceBitForBit) {
  const int width = 97, height = 61, words = 100;
  const cv::Mat image = textured_image(width, height, 6);
  const StackConfig config = sampled_config(image, words);
  StackIntermediates mid;
  // Three average-feature planes (98 x 62 with the border): 6 buffers of texton_mean,
  // 41 bag-of-words planes (26 x 17): 3 buffers per bag, and several passes of soft
  // assignment and scattering.
  const std::uint64_t limit = 98 * 62 * 4 * 3;
  RepresentationStack stack(image, config, StackPath::device, &vulkan(), nullptr, limit, &mid);
  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    const auto r = static_cast<Representation>(bag);
    EXPECT_GT(stack.chunk_count(r), 1) << representation_name(r);
    const ChannelPlanes bins = bow_cell_histograms_ref(mid.assignments[static_cast<std::size_t>(bag)], width, height,
                                                       config.cell, 0, words);
    EXPECT_EQ(stack.integral(r).sums, integral_image_ref(bins, 1).sums) << representation_name(r);
  }
  EXPECT_EQ(stack.chunk_count(Representation::texton_mean), 6);
  EXPECT_EQ(stack.integral(Representation::texton_mean).sums, integral_image_ref(mid.average_values, 1).sums);
  const std::vector<StackQuery> queries = random_queries(width, height, words, 300, 10);
  const std::vector<BoxSumResult> sums = stack.box_sums(queries);
  for (std::size_t i = 0; i < queries.size(); ++i)
    ASSERT_EQ(sums[i], brute_force(queries[i], mid, width, height, config.cell)) << "query " << i;
}

// Both paths from the same image: identical average features; soft assignments that
// differ only at near-tied words (see soft_assign_test.cpp); device bag-of-words
// integrals bit-identical to the reference built from the device's own assignments;
// and box sums of the CPU path equal to brute force too.
TEST_F(RepresentationStackTest, CpuAndDevicePathsAgree) {
  const int width = 64, height = 48, words = 24;
  const cv::Mat image = textured_image(width, height, 7);
  const StackConfig config = sampled_config(image, words);
  StackIntermediates cpu_mid, gpu_mid;
  RepresentationStack cpu(image, config, StackPath::cpu_reference, nullptr, nullptr, 0, &cpu_mid);
  RepresentationStack gpu(image, config, StackPath::device, &vulkan(), nullptr, 0, &gpu_mid);
  EXPECT_EQ(cpu.texton_scale(), gpu.texton_scale());
  EXPECT_EQ(cpu.integral(Representation::texton_mean).sums, gpu.integral(Representation::texton_mean).sums);
  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    const auto r = static_cast<Representation>(bag);
    const SoftAssignment& a = cpu_mid.assignments[static_cast<std::size_t>(bag)];
    const SoftAssignment& b = gpu_mid.assignments[static_cast<std::size_t>(bag)];
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.words.size(); ++i) differing += a.words[i] != b.words[i] || a.weights[i] != b.weights[i];
    EXPECT_LE(differing, a.words.size() / 100) << representation_name(r);
    const ChannelPlanes bins = bow_cell_histograms_ref(b, width, height, config.cell, 0, words);
    EXPECT_EQ(gpu.integral(r).sums, integral_image_ref(bins, 1).sums) << representation_name(r);
    if (differing == 0) {
      EXPECT_EQ(cpu.integral(r).sums, gpu.integral(r).sums) << representation_name(r);
    }
  }
  const std::vector<StackQuery> queries = random_queries(width, height, words, 200, 11);
  const std::vector<BoxSumResult> sums = cpu.box_sums(queries);
  for (std::size_t i = 0; i < queries.size(); ++i)
    ASSERT_EQ(sums[i], brute_force(queries[i], cpu_mid, width, height, config.cell)) << "query " << i;
}

// A vocabulary with per-dimension scales assigns the scaled descriptors.
TEST(RepresentationStackScaling, DimensionScalesApplyBeforeAssignment) {
  const int width = 40, height = 30, words = 16;
  const cv::Mat image = textured_image(width, height, 12);
  StackConfig config = sampled_config(image, words);
  codebook::Codebook& texton = config.codebooks[0];
  texton.dim_scale.assign(static_cast<std::size_t>(texton.dims), 1.0f);
  for (std::size_t d = 0; d < texton.dim_scale.size(); ++d) texton.dim_scale[d] = 0.5f + 0.25f * static_cast<float>(d % 5);
  for (std::size_t i = 0; i < texton.centres.size(); ++i) texton.centres[i] *= texton.dim_scale[i % texton.dim_scale.size()];
  StackIntermediates mid;
  RepresentationStack stack(image, config, StackPath::cpu_reference, nullptr, nullptr, 0, &mid);
  features::DescriptorImage scaled = features::texton_responses(image);
  for (std::size_t i = 0; i < scaled.data.size(); ++i) scaled.data[i] *= texton.dim_scale[i % texton.dim_scale.size()];
  const SoftAssignment expected =
      soft_assign_ref(scaled.data, scaled.dims, {texton.words, texton.dims, texton.centres}, {texton.sigma});
  EXPECT_EQ(mid.assignments[0].words, expected.words);
  EXPECT_EQ(mid.assignments[0].weights, expected.weights);
}

// The fast CPU stack is the reference stack computed faster: every integral image equal.
TEST(RepresentationStackFastCpu, EqualsTheReferenceStack) {
  const cv::Mat image = textured_image(45, 31, 21);
  const StackConfig config = sampled_config(image, 24);
  const RepresentationStack reference(image, config, StackPath::cpu_reference);
  const RepresentationStack fast(image, config, StackPath::cpu_fast);
  for (int r = 0; r < kRepresentations; ++r) {
    const auto representation = static_cast<Representation>(r);
    EXPECT_EQ(fast.integral(representation).sums, reference.integral(representation).sums) << representation_name(representation);
  }
}

TEST(RepresentationStackBounds, TextonScaleKeepsWholeImageSumsInInt32) {
  for (std::size_t pixels : {std::size_t{1}, std::size_t{466616}, std::size_t{1423020}, std::size_t{8000000}}) {
    const std::int32_t scale = texton_fixed_point_scale(pixels);
    const double whole_image_bound = static_cast<double>(pixels) * kTextonResponseBound * scale;
    EXPECT_LT(whole_image_bound, 2147483648.0) << pixels;
    EXPECT_EQ(scale & (scale - 1), 0) << "not a power of two: " << scale;
    if (scale < 256) {
      EXPECT_GE(2.0 * whole_image_bound, 2147483648.0) << "not the largest scale for " << pixels;
    }
  }
  EXPECT_THROW(texton_fixed_point_scale(std::size_t{20000000}), std::invalid_argument);
}

TEST_F(RepresentationStackTest, BadQueriesAreRejected) {
  const cv::Mat image = textured_image(32, 24, 8);
  RepresentationStack stack(image, sampled_config(image, 16), StackPath::device, &vulkan());
  const std::vector<StackQuery> outside{{Representation::sift_words, 32, 0, {0, 0, 1, 1}, 0}};
  EXPECT_THROW(stack.box_sums(outside), std::out_of_range);
  const std::vector<StackQuery> no_word{{Representation::sift_words, 0, 0, {0, 0, 1, 1}, 16}};
  EXPECT_THROW(stack.box_sums(no_word), std::out_of_range);
  const std::vector<StackQuery> no_response{{Representation::texton_mean, 0, 0, {0, 0, 1, 1}, 17}};
  EXPECT_THROW(stack.box_sums(no_response), std::out_of_range);
}

}  // namespace
}  // namespace matchboost
