// Mean field (kernels_ref/mean_field.hpp) with lattice messages against exact
// brute-force message passing, and the local-plane fit (kernels_ref/local_planes.hpp).

#include "kernels_ref/local_planes.hpp"
#include "kernels_ref/mean_field.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace matchboost {
namespace {

constexpr int kWidth = 24, kHeight = 16, kLabels = 8;

// Two regions of different colour: a slanted plane d = 0.45 x + 0.1 y on the left,
// a fronto-parallel d = 6 on the right; a noisy unary around the truth, 10 % of pixels
// without unary (failed inverse matching).
struct Scene {
  std::vector<float> colour, unary, truth, slopes;
  CrfImage image() const { return {kWidth, kHeight, colour}; }
};

Scene make_scene() {
  Scene s;
  testing::Random random(2024);
  const auto unit = [&] { return static_cast<float>(random.next() >> 11) * 0x1.0p-53f; };
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const bool left = x < kWidth / 2;
      for (const float c : left ? std::vector<float>{200, 60, 40} : std::vector<float>{40, 120, 220})
        s.colour.push_back(c + 20.0f * unit() - 10.0f);
      const float d = left ? 0.45f * static_cast<float>(x) + 0.1f * static_cast<float>(y) : 6.0f;
      s.truth.push_back(d);
      s.slopes.insert(s.slopes.end(), {left ? 0.45f : 0.0f, left ? 0.1f : 0.0f});
      const bool valid = unit() > 0.1f;
      for (int l = 0; l < kLabels; ++l)
        s.unary.push_back(valid ? 2.0f * (0.6f * std::min(std::abs(static_cast<float>(l) - d), 3.0f) + 1.6f * unit() - 0.8f)
                                : 0.0f);
    }
  return s;
}

CrfParams test_params(bool planarity) {
  CrfParams p;
  p.sigma_loc = 4.0f;
  p.sigma_app = 20.0f;
  p.sigma_pln = 1.0f;
  p.weight = 3.0f;
  p.iterations = 5;
  p.convergence = 0.0f;
  p.planarity = planarity;
  return p;
}

float max_abs_difference(const std::vector<float>& a, const std::vector<float>& b) {
  float m = 0.0f;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}
double mean_abs_difference(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(static_cast<double>(a[i]) - b[i]);
  return s / static_cast<double>(a.size());
}

TEST(MeanField, LatticeMatchesExactMessagePassingWithoutPlanarity) {
  const Scene s = make_scene();
  const CrfParams params = test_params(false);
  const MeanFieldResult lattice = mean_field(s.image(), s.unary, kLabels, params, MessagePassing::lattice);
  const MeanFieldResult exact = mean_field(s.image(), s.unary, kLabels, params, MessagePassing::brute_force);
  std::vector<float> unary_only(s.unary.size());
  mean_field_update(s.unary, {}, 0.0f, kLabels, unary_only);
  const float error = max_abs_difference(lattice.q, exact.q), moved = max_abs_difference(unary_only, exact.q);
  std::printf("no planarity: marginals max |lattice - exact| %.4f (mean %.5f); the CRF moved them by up to %.4f\n", error,
              mean_abs_difference(lattice.q, exact.q), moved);
  // Measured: max 0.020, mean 0.001 (the lattice's ~4 % filtering error, sec. above,
  // through five updates); bound with 50 % margin, 15x below how far the CRF moves them.
  EXPECT_GT(moved, 0.3f);
  EXPECT_LT(error, 0.03f);
}

// Flow-like labels: a 3 x 3 grid of vectors (label = 3 row + column). Left region at
// grid point (0, 1), right at (2, 2); a noisy unary of the grid distance to it.
TEST(MeanField, LabelGridLatticeMatchesExactMessagePassing) {
  constexpr int kColumns = 3, kGridLabels = 9;
  Scene s = make_scene();
  s.unary.clear();
  testing::Random random(77);
  const auto unit = [&] { return static_cast<float>(random.next() >> 11) * 0x1.0p-53f; };
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const int true_column = x < kWidth / 2 ? 0 : 2, true_row = x < kWidth / 2 ? 1 : 2;
      for (int l = 0; l < kGridLabels; ++l) {
        const float distance = std::hypot(static_cast<float>(l % kColumns - true_column), static_cast<float>(l / kColumns - true_row));
        s.unary.push_back(2.0f * (0.6f * distance + 1.6f * unit() - 0.8f));
      }
    }
  CrfParams params = test_params(false);
  params.label_columns = kColumns;
  const MeanFieldResult lattice = mean_field(s.image(), s.unary, kGridLabels, params, MessagePassing::lattice);
  const MeanFieldResult exact = mean_field(s.image(), s.unary, kGridLabels, params, MessagePassing::brute_force);
  std::vector<float> unary_only(s.unary.size());
  mean_field_update(s.unary, {}, 0.0f, kGridLabels, unary_only);
  const float error = max_abs_difference(lattice.q, exact.q), moved = max_abs_difference(unary_only, exact.q);
  // The grid's compatibility is not the 1-D one over the label index.
  CrfParams one_axis = params;
  one_axis.label_columns = 0;
  const float grid_effect =
      max_abs_difference(exact.q, mean_field(s.image(), s.unary, kGridLabels, one_axis, MessagePassing::brute_force).q);
  std::printf("label grid: marginals max |lattice - exact| %.4f (mean %.5f); the CRF moved them by up to %.4f; "
              "a 1-D compatibility instead changes them by up to %.4f\n",
              error, mean_abs_difference(lattice.q, exact.q), moved, grid_effect);
  // Measured: max 0.0027, mean 0.0002 (smoother marginals than the 8-label scene's, so
  // less of the lattice's error survives); the CRF moves them by 0.34 and the grid's
  // compatibility against the 1-D one changes them by as much.
  EXPECT_GT(moved, 0.2f);
  EXPECT_GT(grid_effect, 0.2f);
  EXPECT_LT(error, 0.005f);
  // The grid must divide the labels, and has no planes.
  params.label_columns = 4;
  EXPECT_THROW(mean_field(s.image(), s.unary, kGridLabels, params), std::invalid_argument);
  params.label_columns = kColumns;
  params.planarity = true;
  EXPECT_THROW(mean_field(s.image(), s.unary, kGridLabels, params), std::invalid_argument);
}

TEST(MeanField, PlanarMessagesAgainstExactBruteForce) {
  // Fixed marginals (one mean-field step from the unary) and the true planes: the moment
  // matching alone (exact filtering), and with the lattice, against exact messages.
  const Scene s = make_scene();
  const CrfParams params = test_params(true);
  std::vector<float> q(s.unary.size());
  mean_field_update(s.unary, {}, 0.0f, kLabels, q);
  const std::vector<float> features = crf_features(s.image(), params);
  const PermutohedralLattice lattice(features, 5);
  std::vector<float> exact(q.size()), moments(q.size()), lattice_moments(q.size()), flat(q.size());
  exact_messages(s.image(), params, q, kLabels, s.slopes, exact);
  filtered_messages(brute_force_filter(features, 5), s.image(), q, kLabels, s.slopes, params.sigma_pln, moments);
  filtered_messages(lattice_filter(lattice), s.image(), q, kLabels, s.slopes, params.sigma_pln, lattice_moments);
  exact_messages(s.image(), params, q, kLabels, {}, flat);
  const float moment_error = max_abs_difference(moments, exact), total_error = max_abs_difference(lattice_moments, exact);
  const float planarity_effect = max_abs_difference(flat, exact);
  std::printf("planar messages: max error moment matching %.4f (mean %.5f), with lattice %.4f (mean %.5f); "
              "planes change messages by up to %.4f\n",
              moment_error, mean_abs_difference(moments, exact), total_error, mean_abs_difference(lattice_moments, exact),
              planarity_effect);
  // Measured (messages lie in [0, 1]): moment matching alone max 0.047 / mean 0.0071,
  // with the lattice max 0.051 / mean 0.0084, where the planes themselves change the
  // messages by up to 0.28. The moment-matching error comes from pixels whose
  // neighbourhood mixes the two regions (the shift distribution is then bimodal).
  EXPECT_GT(planarity_effect, 0.2f);
  EXPECT_LT(moment_error, 0.07f);
  EXPECT_LT(mean_abs_difference(moments, exact), 0.01);
  EXPECT_LT(total_error, 0.075f);
  EXPECT_LT(mean_abs_difference(lattice_moments, exact), 0.012);
}

TEST(MeanField, LatticeMatchesExactMessagePassingWithPlanarity) {
  const Scene s = make_scene();
  const CrfParams params = test_params(true);
  const MeanFieldResult lattice = mean_field(s.image(), s.unary, kLabels, params, MessagePassing::lattice);
  const MeanFieldResult exact = mean_field(s.image(), s.unary, kLabels, params, MessagePassing::brute_force);
  const float error = max_abs_difference(lattice.q, exact.q);
  std::vector<float> per_pixel(s.colour.size() / 3, 0.0f);
  for (std::size_t i = 0; i < lattice.q.size(); ++i)
    per_pixel[i / kLabels] = std::max(per_pixel[i / kLabels], std::abs(lattice.q[i] - exact.q[i]));
  std::sort(per_pixel.begin(), per_pixel.end());
  const float p95 = per_pixel[per_pixel.size() * 95 / 100];
  const double mean = mean_abs_difference(lattice.q, exact.q);
  std::printf("planarity: marginals max |lattice - exact| %.4f, 95th percentile over pixels %.4f, mean %.5f\n", error, p95,
              mean);
  // Measured: 95 % of pixels within 0.058, mean 0.0055; the worst few pixels (max 0.31)
  // are near-ties whose argmax differs between the two runs at some iteration, so RANSAC
  // fits them a different plane (the fit is discontinuous in its input labels).
  EXPECT_LT(p95, 0.08f);
  EXPECT_LT(mean, 0.008);
}

TEST(MeanField, PlanarityRecoversTheSlantedPlaneBetter) {
  const Scene s = make_scene();
  // Mean |argmax label - truth| over the slanted region (the truth is not integer, so
  // 0.25 is about the floor).
  const auto slanted_error = [&](const std::vector<float>& q) {
    const std::vector<int> labels = argmax_labels(q, kLabels);
    double sum = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (i % kWidth < kWidth / 2) {
        sum += std::abs(static_cast<float>(labels[i]) - s.truth[i]);
        ++count;
      }
    return sum / count;
  };
  CrfParams flat = test_params(false), planar = test_params(true);
  flat.iterations = planar.iterations = 10;
  std::vector<float> unary_only(s.unary.size());
  mean_field_update(s.unary, {}, 0.0f, kLabels, unary_only);
  const double unary_error = slanted_error(unary_only);
  const double flat_error = slanted_error(mean_field(s.image(), s.unary, kLabels, flat).q);
  const double planar_error = slanted_error(mean_field(s.image(), s.unary, kLabels, planar).q);
  std::printf("slanted region, mean |label - truth|: unary %.3f, CRF %.3f, CRF + planarity %.3f\n", unary_error, flat_error,
              planar_error);
  EXPECT_LT(flat_error, unary_error);
  EXPECT_LT(planar_error, flat_error);
}

TEST(MeanField, RunsAreBitIdentical) {
  const Scene s = make_scene();
  const CrfParams params = test_params(true);
  EXPECT_EQ(mean_field(s.image(), s.unary, kLabels, params).q, mean_field(s.image(), s.unary, kLabels, params).q);
}

TEST(MeanField, ExcludedLabelsStayAtZero) {
  std::vector<float> unary{0.0f, INFINITY, 1.0f, INFINITY, INFINITY, INFINITY}, q(6);
  mean_field_update(unary, {}, 0.0f, 3, q);
  EXPECT_EQ(q[1], 0.0f);
  EXPECT_NEAR(q[0], 1.0f / (1.0f + std::exp(-1.0f)), 1e-6f);
  for (int l = 3; l < 6; ++l) EXPECT_FLOAT_EQ(q[static_cast<std::size_t>(l)], 1.0f / 3.0f);  // all excluded: uniform
}

TEST(LocalPlanes, RecoversAnExactPlane) {
  // Labels on the plane 2 + 0.25 x - 0.125 y (rounded): RANSAC with least-squares
  // refinement finds the slope to within the rounding's effect.
  const int w = 40, h = 30;
  std::vector<float> colour(static_cast<std::size_t>(3 * w * h), 100.0f);
  std::vector<int> labels;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) labels.push_back(static_cast<int>(std::lround(8.0 + 0.25 * x - 0.125 * y)));
  PlaneFitParams params;
  params.sigma_loc = 4.0f;
  const std::vector<float> slopes = fit_local_planes(w, h, colour, labels, params);
  int good = 0;
  for (std::size_t i = 0; i < labels.size(); ++i)
    good += std::abs(slopes[2 * i] - 0.25f) < 0.05f && std::abs(slopes[2 * i + 1] + 0.125f) < 0.05f;
  // Slope error per pixel (larger component), over all pixels and at least 2 σ_loc from
  // the border. Measured: median 0.017 overall, interior median 0.015 and max 0.042
  // (with the plane anchored at the pixel's own rounded label, as eq. 7 has it: 0.028,
  // 0.020 and 0.086); near the border the samples are one-sided.
  std::vector<float> all, interior;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * w + x);
      const float e = std::max(std::abs(slopes[2 * i] - 0.25f), std::abs(slopes[2 * i + 1] + 0.125f));
      all.push_back(e);
      if (x >= 8 && x < w - 8 && y >= 8 && y < h - 8) interior.push_back(e);
    }
  std::sort(all.begin(), all.end());
  std::sort(interior.begin(), interior.end());
  std::printf("slope error: median %.4f; interior median %.4f, max %.4f; within 0.05 at %d of %zu pixels\n",
              all[all.size() / 2], interior[interior.size() / 2], interior.back(), good, labels.size());
  EXPECT_LT(all[all.size() / 2], 0.03f);
  EXPECT_LT(interior[interior.size() / 2], 0.025f);
  EXPECT_LT(interior.back(), 0.06f);
  EXPECT_EQ(slopes, fit_local_planes(w, h, colour, labels, params));  // deterministic
}

TEST(LocalPlanes, AnOutlierLabelGetsTheSlopeOfTheSurfaceAroundIt) {
  // The plane 8 + 0.25 x, with one pixel's label 6 too high (a unary's typical outlier):
  // its fitted slope is still the surface's, not a plane bent through its wrong label.
  const int w = 41, h = 31, cx = 20, cy = 15;
  std::vector<float> colour(static_cast<std::size_t>(3 * w * h), 100.0f);
  std::vector<int> labels;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) labels.push_back(static_cast<int>(std::lround(8.0 + 0.25 * x)) + (x == cx && y == cy ? 6 : 0));
  PlaneFitParams params;
  params.sigma_loc = 4.0f;
  const std::vector<float> slopes = fit_local_planes(w, h, colour, labels, params);
  const std::size_t i = static_cast<std::size_t>(cy * w + cx);
  EXPECT_NEAR(slopes[2 * i], 0.25f, 0.05f);
  EXPECT_NEAR(slopes[2 * i + 1], 0.0f, 0.05f);
}

}  // namespace
}  // namespace matchboost
