#include "kernels_ref/local_planes.hpp"

#include "kernels_ref/masked_select.hpp"
#include "util/parallel.hpp"
#include "util/splitmix64.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

struct Neighbour {
  float dx, dy, dd, weight;  // offset to the neighbour, its label minus ours, colour kernel
};

// A local plane dd ≈ offset + p·(dx, dy) in the pixel's own frame (dd: label minus the
// pixel's).
struct Plane {
  float offset = 0.0f, px = 0.0f, py = 0.0f;
  float residual(const Neighbour& n) const { return n.dd - offset - px * n.dx - py * n.dy; }
};

// A pixel's candidate planes, coefficient by coefficient, and their supports.
struct Candidates {
  std::vector<float> offset, px, py, support;
  void clear() { offset.clear(), px.clear(), py.clear(); }
  void add(const Plane& p) { offset.push_back(p.offset), px.push_back(p.px), py.push_back(p.py); }
  Plane at(std::size_t k) const { return {offset[k], px[k], py[k]}; }
  std::size_t size() const { return offset.size(); }
};

// The support of every candidate plane: the summed weight of the neighbours within
// `inlier` of it. Each candidate's sum runs over the neighbours in their order, so it is
// the sum a loop over one plane would give, bit for bit; the loop over the candidates
// inside it is what compiles to SIMD code (a plane at a time is a serial chain of adds
// behind an unpredictable branch, most of the fit's time).
void supports(std::span<const Neighbour> neighbours, float inlier, Candidates& c) {
  c.support.assign(c.size(), 0.0f);
  for (const Neighbour& n : neighbours)
    for (std::size_t k = 0; k < c.size(); ++k) {
      const float residual = n.dd - c.offset[k] - c.px[k] * n.dx - c.py[k] * n.dy;  // as Plane::residual
      c.support[k] += masked_select(std::abs(residual) <= inlier, n.weight, 0.0f);
    }
}

float support(std::span<const Neighbour> neighbours, const Plane& plane, float inlier, Candidates& scratch) {
  scratch.clear();
  scratch.add(plane);
  supports(neighbours, inlier, scratch);
  return scratch.support[0];
}

// The plane through three samples; false when they are collinear.
bool through(const Neighbour& a, const Neighbour& b, const Neighbour& c, Plane& plane) {
  // Offsets relative to a: (dx, dy) of b - a and c - a are integer, so det is 0 or >= 1.
  const float bx = b.dx - a.dx, by = b.dy - a.dy, cx = c.dx - a.dx, cy = c.dy - a.dy;
  const float bd = b.dd - a.dd, cd = c.dd - a.dd;
  const float det = bx * cy - cx * by;
  if (std::abs(det) < 0.5f) return false;
  plane.px = (bd * cy - cd * by) / det;
  plane.py = (bx * cd - cx * bd) / det;
  plane.offset = a.dd - plane.px * a.dx - plane.py * a.dy;
  return true;
}

// Weighted least squares over the inliers of `plane` (offset and slope); false when the
// inliers do not determine a plane.
bool refine(std::span<const Neighbour> neighbours, float inlier, Plane& plane) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d right = Eigen::Vector3d::Zero();
  for (const Neighbour& n : neighbours) {
    if (std::abs(plane.residual(n)) > inlier) continue;
    const Eigen::Vector3d row(1.0, n.dx, n.dy);
    normal += static_cast<double>(n.weight) * row * row.transpose();
    right += static_cast<double>(n.weight) * static_cast<double>(n.dd) * row;
  }
  const Eigen::LDLT<Eigen::Matrix3d> solver(normal);
  if (solver.info() != Eigen::Success || !(solver.rcond() > 1e-9)) return false;
  const Eigen::Vector3d solution = solver.solve(right);
  plane = {static_cast<float>(solution[0]), static_cast<float>(solution[1]), static_cast<float>(solution[2])};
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
    Candidates candidates;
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
      // The pixel itself is a sample too (k_ii = 1), but not an anchor: the plane's
      // offset is free, so a pixel whose own label is an outlier still gets the slope
      // of the surface around it rather than one bent through its wrong label.
      neighbours.push_back({0.0f, 0.0f, 0.0f, 1.0f});
      if (neighbours.size() < 3) continue;  // p = 0
      // The hypotheses in draw order, p = 0 first, then their supports all at once; the
      // best is the first of the largest support among the planes not too steep.
      const auto count = static_cast<std::uint64_t>(neighbours.size());
      const auto steep = [&](const Plane& plane) {
        return std::abs(plane.px) > params.max_slope || std::abs(plane.py) > params.max_slope;
      };
      candidates.clear();
      candidates.add(Plane{});
      for (int h = 0; h < params.hypotheses; ++h) {
        const Neighbour& a = neighbours[random.below(count)];
        const Neighbour& b = neighbours[random.below(count)];
        const Neighbour& c = neighbours[random.below(count)];
        candidates.add({a.dd, 0.0f, 0.0f});  // fronto-parallel at a's label
        Plane plane;
        if (through(a, b, c, plane) && !steep(plane)) candidates.add(plane);
      }
      supports(neighbours, params.inlier, candidates);
      std::size_t best_k = 0;
      for (std::size_t k = 1; k < candidates.size(); ++k)
        if (candidates.support[k] > candidates.support[best_k]) best_k = k;
      Plane best = candidates.at(best_k);
      const float best_support = candidates.support[best_k];
      // Least squares on the inliers, kept unless it loses support.
      Plane refined = best;
      if (refine(neighbours, params.inlier, refined) && !steep(refined) &&
          support(neighbours, refined, params.inlier, candidates) >= best_support)
        best = refined;
      slopes[2 * i] = best.px;
      slopes[2 * i + 1] = best.py;
    }
  });
  return slopes;
}

}  // namespace matchboost
