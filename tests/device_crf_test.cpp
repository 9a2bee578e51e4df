// The CRF on the Vulkan device (host/crf/device_lattice.hpp, device_mean_field.hpp)
// against the CPU reference (kernels_ref/permutohedral.hpp, mean_field.hpp), with the
// validation layer on.

#include "host/crf/device_lattice.hpp"
#include "host/crf/device_mean_field.hpp"
#include "host/crf/marginal_agreement.hpp"
#include "kernels_ref/mean_field.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace matchboost {
namespace {

using testing::vulkan;

// A stereo-like problem of any size: four colour regions (with noise), a slanted plane
// over most of the label range on the left half and fronto-parallel layers on the right; a noisy
// unary around the truth; 10 % of pixels without unary on any label (failed inverse
// matching) and, on the others, labels that would leave the right image (l > x) excluded
// (+inf), as in stereo_unary.
struct Scene {
  int width = 0, height = 0, labels = 0;
  std::vector<float> colour, unary;
  CrfImage image() const { return {width, height, colour}; }
};

Scene make_scene(int width, int height, int labels, std::uint64_t seed) {
  Scene s{width, height, labels, {}, {}};
  testing::Random random(seed);
  const auto unit = [&] { return static_cast<float>(random.next() >> 11) * 0x1.0p-53f; };
  const float top = static_cast<float>(labels - 1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const bool left = x < width / 2, upper = y < height / 2;
      const float base[4][3] = {{200, 60, 40}, {40, 120, 220}, {90, 200, 90}, {160, 160, 30}};
      const float* c = base[(left ? 0 : 1) + (upper ? 0 : 2)];
      for (int k = 0; k < 3; ++k) s.colour.push_back(c[k] + 30.0f * unit() - 15.0f);
      const float fx = static_cast<float>(x) / static_cast<float>(width), fy = static_cast<float>(y) / static_cast<float>(height);
      const float d = left ? top * (1.2f * fx + 0.1f * fy) : (upper ? 0.3f : 0.7f) * top;
      const bool valid = unit() > 0.1f;
      for (int l = 0; l < labels; ++l) {
        const float cost = 0.6f * std::min(std::abs(static_cast<float>(l) - d), 3.0f) + 1.6f * unit() - 0.8f;
        s.unary.push_back(!valid ? 0.0f : l > x ? INFINITY : 2.0f * cost);
      }
    }
  return s;
}

CrfParams params_for(bool planarity, int iterations) {
  CrfParams p;
  p.iterations = iterations;
  p.convergence = 0.0f;  // run every iteration
  p.planarity = planarity;
  return p;
}

// Distance in units in the last place between two finite floats of the same sign (0 for
// equal bits).
std::uint32_t ulp_distance(float a, float b) {
  const auto ia = std::bit_cast<std::int32_t>(a), ib = std::bit_cast<std::int32_t>(b);
  return static_cast<std::uint32_t>(std::abs(static_cast<std::int64_t>(ia) - static_cast<std::int64_t>(ib)));
}

std::uint32_t max_ulp_distance(const std::vector<float>& a, const std::vector<float>& b) {
  std::uint32_t worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, ulp_distance(a[i], b[i]));
  return worst;
}

std::vector<float> random_values(std::size_t count, std::uint64_t seed) {
  testing::Random random(seed);
  std::vector<float> v(count);
  for (float& x : v) x = static_cast<float>(random.next() >> 40) * 0x1.0p-24f;  // [0, 1)
  return v;
}

// The filter is the reference's arithmetic in the reference's order (no fused
// multiply-adds); addition and multiplication are correctly rounded in Vulkan, division
// within 2.5 ULP, so device and reference differ by at most 3 ULP (0 on lavapipe, whose
// division is IEEE). A Middlebury-size image (450 x 375): its lattice has the real
// structure (hundreds of thousands of lattice points, long splat lists).
class DeviceLatticeTest : public testing::VulkanTest {};

TEST_F(DeviceLatticeTest, FilterMatchesTheReferenceWithinDivisionRounding) {
  const Scene s = make_scene(450, 375, 1, 11);
  const PermutohedralLattice lattice(crf_features(s.image(), CrfParams{}), 5);
  const int channels = 6;
  const std::vector<float> in = random_values(lattice.points() * channels, 5);
  std::vector<float> expected(in.size());
  lattice.filter_normalised(in, channels, expected);
  DeviceLattice device(vulkan(), lattice, channels * sizeof(float));
  const std::vector<float> actual = device.filter_normalised(in, channels);
  const std::uint32_t ulps = max_ulp_distance(actual, expected);
  std::printf("450x375: %zu lattice points, device vs reference filter: max %u ULP\n", lattice.lattice_points(), ulps);
  EXPECT_LE(ulps, 3u);
  EXPECT_EQ(device.filter_normalised(in, channels), actual);  // the same bits run to run
}

// Tiny binding limit and loop budget: values bound in many chunks, lattice blocks of a
// few channels, splat lists cut into rounds of 6 entries. The split keeps every sum's
// order, so the result is the unsplit device result bit for bit.
TEST_F(DeviceLatticeTest, SplitWorkGivesTheSameBits) {
  const Scene s = make_scene(64, 48, 1, 12);
  const PermutohedralLattice lattice(crf_features(s.image(), CrfParams{}), 5);
  const int channels = 40;
  const std::vector<float> in = random_values(lattice.points() * channels, 6);
  const std::uint64_t limit = std::max({lattice.neighbours().size_bytes(), lattice.splat_entries().size_bytes(),
                                        lattice.lattice_points() * 8 + 256});
  DeviceLattice whole(vulkan(), lattice, channels * sizeof(float));
  DeviceLattice split(vulkan(), lattice, channels * sizeof(float), limit, /*loop_budget=*/7);
  EXPECT_EQ(whole.chunks().count(), 1u);
  EXPECT_GT(split.chunks().count(), 2u);
  EXPECT_LT(split.block_channels(), channels);
  EXPECT_GT(split.splat_passes(), 2 * split.chunks().count());
  const std::vector<float> reference = whole.filter_normalised(in, channels);
  EXPECT_EQ(split.filter_normalised(in, channels), reference);
  std::vector<float> expected(in.size());
  lattice.filter_normalised(in, channels, expected);
  EXPECT_LE(max_ulp_distance(reference, expected), 3u);
}

class DeviceMeanFieldTest : public testing::VulkanTest {};

// Marginals of the device against the reference. The filtered values are the same
// floats (above); the messages and the softmax are evaluated in float on the device and
// in double in the reference. Energies here are at most ~20, so each evaluation is off
// by ~1e-6 of an energy unit and a marginal by at most q(1 - q) times that; the pairwise
// weight (2) carries it into the next iteration. Measured max 3e-7 at 160 x 120 x 16
// labels after 3 iterations; bound 1e-5, which still rules out any real difference in
// the update (a wrong term moves marginals by > 1e-2).
TEST_F(DeviceMeanFieldTest, FlatMarginalsMatchTheReference) {
  const Scene s = make_scene(160, 120, 16, 21);
  const CrfParams params = params_for(false, 3);
  const MeanFieldResult expected = mean_field(s.image(), s.unary, s.labels, params);
  const MeanFieldResult actual = DeviceMeanField(vulkan(), s.image(), s.labels, params).run(s.unary);
  const MarginalAgreement a = compare_marginals(expected.q, actual.q, s.labels, 1e-4f, 1e-5f);
  std::printf("flat 160x120x16: %s\n", a.describe().c_str());
  EXPECT_EQ(actual.iterations, 3);
  EXPECT_LT(a.max_abs, 1e-5);
  EXPECT_EQ(a.argmax_differ_not_tie, 0u);
  for (std::size_t k = 0; k < expected.changes.size(); ++k) EXPECT_NEAR(actual.changes[k], expected.changes[k], 1e-5);
}

// A label grid (flow vectors: 16 labels as 4 x 4, no planes), the messages gathered per
// target along one grid axis, then the other: the same float-against-double rounding as
// the flat case above, the same bound. A loop budget of 60 splits the targets into four
// ranges of four (a target's 11 sources along an axis are 12 loop iterations; the
// update's three passes over 16 labels need 51).
TEST_F(DeviceMeanFieldTest, LabelGridMarginalsMatchTheReference) {
  const Scene s = make_scene(80, 60, 16, 25);
  CrfParams params = params_for(false, 3);
  params.label_columns = 4;
  const MeanFieldResult expected = mean_field(s.image(), s.unary, s.labels, params);
  for (const std::uint32_t budget : {0u, 60u}) {
    const MeanFieldResult actual = DeviceMeanField(vulkan(), s.image(), s.labels, params, 0, budget).run(s.unary);
    const MarginalAgreement a = compare_marginals(expected.q, actual.q, s.labels, 1e-4f, 1e-5f);
    std::printf("label grid 80x60x(4x4), loop budget %u: %s\n", budget, a.describe().c_str());
    EXPECT_LT(a.max_abs, 1e-5) << budget;
    EXPECT_EQ(a.argmax_differ_not_tie, 0u) << budget;
  }
  params.planarity = true;
  EXPECT_THROW(DeviceMeanField(vulkan(), s.image(), s.labels, params), std::invalid_argument);
}

// Flow's label count: the 625 vectors of --flow-range 12 as a 25 x 25 grid, on a small
// image (each pixel's marginals are 625 floats, the lattice filters 625 channels in
// blocks). The same bound as the 4 x 4 grid above.
TEST_F(DeviceMeanFieldTest, FlowSizeLabelGridMatchesTheReference) {
  const Scene s = make_scene(24, 16, 625, 26);
  CrfParams params = params_for(false, 3);
  params.label_columns = 25;
  const MeanFieldResult expected = mean_field(s.image(), s.unary, s.labels, params);
  const MeanFieldResult actual = DeviceMeanField(vulkan(), s.image(), s.labels, params).run(s.unary);
  const MarginalAgreement a = compare_marginals(expected.q, actual.q, s.labels, 1e-4f, 1e-5f);
  std::printf("label grid 24x16x(25x25): %s\n", a.describe().c_str());
  EXPECT_LT(a.max_abs, 1e-5);
  EXPECT_EQ(a.argmax_differ_not_tie, 0u);
}

// With planarity the plane fit reads the argmax labels, and a near-tie (the top two
// marginals within float rounding) may be decided differently by the two runs: that
// pixel's label, then the RANSAC inliers and planes of pixels around it differ, so their
// marginals differ by far more than rounding for an iteration or two (measured on the
// 96 x 72 version of this scene: one near-tie after iteration 2; after iteration 3, 3 of
// 6912 pixels beyond 1e-5, at most 0.06; by iteration 5 all within 1e-5 again; at 80 x 60
// no near-tie, max 1e-6). So: every argmax difference is a
// near-tie or one of those pixels, they are under 1 % of the image, and the mean
// difference stays at rounding level (measured 1.5e-6 at 96 x 72, bound 1e-5).
TEST_F(DeviceMeanFieldTest, PlanarMarginalsMatchTheReferenceAndRepeatBitForBit) {
  const Scene s = make_scene(80, 60, 16, 22);
  const CrfParams params = params_for(true, 3);
  const MeanFieldResult expected = mean_field(s.image(), s.unary, s.labels, params);
  DeviceMeanField device(vulkan(), s.image(), s.labels, params);
  const MeanFieldResult first = device.run(s.unary), second = device.run(s.unary);
  EXPECT_EQ(first.q, second.q);
  const MarginalAgreement a = compare_marginals(expected.q, first.q, s.labels, 1e-4f, 1e-5f);
  std::printf("planar 80x60x16: %s\n", a.describe().c_str());
  EXPECT_LE(a.argmax_differ_not_tie, a.pixels_beyond);
  EXPECT_LE(a.pixels_beyond, a.pixels / 100);
  EXPECT_LT(a.mean_abs, 1e-5);
  EXPECT_EQ(device.stats().planes_ms.size(), 3u);
}

// In lockstep (the reference fed the planes the device run fitted, as `matchboost bench`
// checks it) no near-tie can change a plane. On this scene the planar marginals then
// agree within float rounding on every pixel over twice the iterations above (measured
// max 1.3e-6), so the planes the device was given are the planes it used.
TEST_F(DeviceMeanFieldTest, PlanarMarginalsInLockstepAgreeWithinRoundingEverywhere) {
  const Scene s = make_scene(96, 72, 16, 25);
  const CrfParams params = params_for(true, 6);
  PlaneRecording device_planes;
  DeviceMeanField device(vulkan(), s.image(), s.labels, params);
  const MeanFieldResult actual = device.run(s.unary, device_planes.record(ransac_plane_fit(s.image(), params)));
  ASSERT_EQ(device_planes.iterations(), 6u);
  const MeanFieldResult expected =
      mean_field(s.image(), s.unary, s.labels, params, MessagePassing::lattice, device_planes.replay());
  const MarginalAgreement a = compare_marginals(expected.q, actual.q, s.labels, 1e-4f, 1e-5f);
  std::printf("planar 96x72x16 in lockstep, 6 iterations: %s\n", a.describe().c_str());
  EXPECT_EQ(a.pixels_beyond, 0u);
  EXPECT_EQ(a.argmax_differ_not_tie, 0u);
  // A fit of the wrong size is refused, not read past its end.
  EXPECT_THROW(device.run(s.unary, [](int, std::span<const int>) { return std::vector<float>(3); }), std::invalid_argument);
  EXPECT_THROW(mean_field(s.image(), s.unary, s.labels, params, MessagePassing::lattice,
                          [](int, std::span<const int>) { return std::vector<float>(3); }),
               std::invalid_argument);
}

// Limits that force every split: pixel chunks, lattice blocks, splat rounds and target
// label ranges in the messages; the result still agrees with the reference.
TEST_F(DeviceMeanFieldTest, SplitWorkStillMatchesTheReference) {
  const Scene s = make_scene(64, 48, 12, 23);
  const CrfParams params = params_for(true, 2);
  const PermutohedralLattice lattice(crf_features(s.image(), params), 5);
  const std::uint64_t limit = std::max({lattice.neighbours().size_bytes(), lattice.splat_entries().size_bytes(),
                                        lattice.lattice_points() * 8 + 256});
  const MeanFieldResult expected = mean_field(s.image(), s.unary, s.labels, params);
  DeviceMeanField device(vulkan(), s.image(), s.labels, params, limit, /*loop_budget=*/64);
  EXPECT_GT(device.lattice().chunks().count(), 2u);
  const MeanFieldResult actual = device.run(s.unary);
  const MarginalAgreement a = compare_marginals(expected.q, actual.q, s.labels, 1e-4f, 1e-5f);
  std::printf("split planar 64x48x12: %s\n", a.describe().c_str());
  EXPECT_LE(a.argmax_differ_not_tie, a.pixels_beyond);
  EXPECT_LE(a.pixels_beyond, a.pixels / 100);
  EXPECT_LT(a.mean_abs, 1e-5);
}

TEST_F(DeviceMeanFieldTest, RefusesWhatItCannotDo) {
  const Scene s = make_scene(16, 8, 40, 24);
  const CrfParams params = params_for(false, 1);
  // 40 labels need 3 x 40 + 3 loop iterations in the update.
  EXPECT_THROW(DeviceMeanField(vulkan(), s.image(), s.labels, params, 0, 100), std::runtime_error);
  DeviceMeanField device(vulkan(), s.image(), s.labels, params);
  EXPECT_THROW(device.run(std::vector<float>(s.unary.size() - 1)), std::invalid_argument);
  EXPECT_THROW(DeviceMeanField(vulkan(), s.image(), 0, params), std::invalid_argument);
}

}  // namespace
}  // namespace matchboost
