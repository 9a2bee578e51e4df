#include "kernels_ref/local_planes.hpp"

#include "host/codebook/splitmix64.hpp"
#include "host/parallel.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

struct Neighbour {
  float dx, dy, dd, weight;  // offset to the neighbour, its label minus ours, colour kernel
};

float support(std::span<const Neighbour> neighbours, float px, float py, float inlier) {
  float sum = 0.0f;
  for (const Neighbour& n : neighbours)
    if (std::abs(n.dd - px * n.dx - py * n.dy) <= inlier) sum += n.weight;
  return sum;
}

// Weighted least squares through the origin, dd ≈ p·(dx, dy), over the inliers of p.
// Returns false when the inliers do not determine a plane.
bool refine(std::span<const Neighbour> neighbours, float inlier, float& px, float& py) {
  double sxx = 0, sxy = 0, syy = 0, sxd = 0, syd = 0;
  for (const Neighbour& n : neighbours) {
    if (std::abs(n.dd - px * n.dx - py * n.dy) > inlier) continue;
    sxx += n.weight * n.dx * n.dx;
    sxy += n.weight * n.dx * n.dy;
    syy += n.weight * n.dy * n.dy;
    sxd += n.weight * n.dx * n.dd;
    syd += n.weight * n.dy * n.dd;
  }
  const double det = sxx * syy - sxy * sxy;
  if (!(det > 1e-6 * (sxx * syy + 1e-12))) return false;
  px = static_cast<float>((syy * sxd - sxy * syd) / det);
  py = static_cast<float>((sxx * syd - sxy * sxd) / det);
  return true;
}

}  // namespace

std::vector<float> fit_local_planes(int width, int height, std::span<const float> colour, std::span<const int> labels,
                                    const PlaneFitParams& params) {
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(std::max(height, 0));
  if (width < 1 || height < 1 || colour.size() != 3 * n || labels.size() != n)
    throw std::invalid_argument("local planes: expected " + std::to_string(width) + "x" + std::to_string(height) +
                                " labels and colours");
  if (params.samples < 2 || params.hypotheses < 0 || !(params.sigma_loc > 0.0f) || !(params.sigma_app > 0.0f))
    throw std::invalid_argument("local planes: need >= 2 samples, >= 0 hypotheses and positive kernel widths");
  std::vector<float> slopes(2 * n, 0.0f);
  const float app = 1.0f / (2.0f * params.sigma_app * params.sigma_app);
  parallel_for(0, height, [&](std::ptrdiff_t row) {
    const int y = static_cast<int>(row);
    std::vector<Neighbour> neighbours;
    for (int x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
      codebook::SplitMix64 random(codebook::derive_seed(params.seed, i));
      neighbours.clear();
      for (int attempt = 0; attempt < 4 * params.samples && static_cast<int>(neighbours.size()) < params.samples; ++attempt) {
        // Box-Muller: two independent standard normals from two uniforms.
        const double radius = std::sqrt(-2.0 * std::log(1.0 - random.unit()));
        const double angle = 2.0 * std::numbers::pi * random.unit();
        const auto dx = static_cast<int>(std::lround(params.sigma_loc * radius * std::cos(angle)));
        const auto dy = static_cast<int>(std::lround(params.sigma_loc * radius * std::sin(angle)));
        const int xj = x + dx, yj = y + dy;
        if ((dx == 0 && dy == 0) || xj < 0 || xj >= width || yj < 0 || yj >= height) continue;
        const std::size_t j = static_cast<std::size_t>(yj) * static_cast<std::size_t>(width) + static_cast<std::size_t>(xj);
        float c2 = 0.0f;
        for (std::size_t c = 0; c < 3; ++c) c2 += (colour[3 * i + c] - colour[3 * j + c]) * (colour[3 * i + c] - colour[3 * j + c]);
        neighbours.push_back({static_cast<float>(dx), static_cast<float>(dy), static_cast<float>(labels[j] - labels[i]),
                              std::exp(-c2 * app)});
      }
      if (neighbours.size() < 2) continue;  // p = 0
      float best_x = 0.0f, best_y = 0.0f, best = support(neighbours, 0.0f, 0.0f, params.inlier);
      const auto count = static_cast<std::uint64_t>(neighbours.size());
      for (int h = 0; h < params.hypotheses; ++h) {
        const Neighbour& a = neighbours[random.below(count)];
        const Neighbour& b = neighbours[random.below(count)];
        const float det = a.dx * b.dy - b.dx * a.dy;  // integer offsets: 0 or |det| >= 1
        if (std::abs(det) < 0.5f) continue;
        const float px = (a.dd * b.dy - b.dd * a.dy) / det, py = (a.dx * b.dd - b.dx * a.dd) / det;
        if (std::abs(px) > params.max_slope || std::abs(py) > params.max_slope) continue;
        const float s = support(neighbours, px, py, params.inlier);
        if (s > best) {
          best = s;
          best_x = px;
          best_y = py;
        }
      }
      float rx = best_x, ry = best_y;
      if (refine(neighbours, params.inlier, rx, ry) && std::abs(rx) <= params.max_slope &&
          std::abs(ry) <= params.max_slope && support(neighbours, rx, ry, params.inlier) >= best)
        best_x = rx, best_y = ry;
      slopes[2 * i] = best_x;
      slopes[2 * i + 1] = best_y;
    }
  });
  return slopes;
}

}  // namespace matchboost
