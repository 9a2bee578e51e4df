#include "host/stumps_fast_stereo.hpp"

#include "host/parallel.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <vector>

namespace matchboost {

namespace {

constexpr int kVectorsPerPass = 8;      // accumulator vectors one pass keeps in registers
constexpr std::size_t kStumpBlock = 32; // stumps whose tables are built before a pass over a row

using f32x8 = float __attribute__((vector_size(32)));
using u32x8 = std::uint32_t __attribute__((vector_size(32)));
constexpr std::size_t kVectorLanes = sizeof(u32x8) / sizeof(std::uint32_t);
constexpr int kLanes = static_cast<int>(kVectorLanes);

constexpr float kMasked = std::numeric_limits<float>::quiet_NaN();

// One stump in one row: its rectangle cropped to the rows both positions share.
struct StumpRow {
  const StumpSpec* spec = nullptr;
  int y0 = 0, y1 = 0;        // the rows of the common window, relative to the pixel's grid row
  float threshold = 0.0f;    // spec->threshold * area of the window where no column is cropped
  int first_pixel = 0;       // pixels (of either image) whose grid column has the rectangle uncropped:
  int last_pixel = -1;       // [first_pixel, last_pixel], empty when last < first
};

// Tables of a block of stumps for one row. r2 holds image 2's box sums reversed and
// padded so that candidate k of pixel x reads r2[origin - x + k], the sum at
// x2 = x - d_min - k (so r2[j] is x2 = origin - d_min - j), NaN outside the image: the
// candidates of a pixel read ascending memory.
struct BlockTables {
  int width = 0, r2_len = 0, origin = 0;
  std::vector<StumpRow> rows;
  std::vector<float> f1, r2, thresholds;
  std::vector<std::uint32_t> a;
  std::vector<std::uint32_t> magnitude;  // per stump: ANDed into the difference, clears the sign of absolute stumps
  std::vector<std::uint32_t> columns1, columns2;  // [stump][grid column]: sums over the window's rows

  void prepare(int w, int d_min, int padded_candidates) {
    width = w;
    const int before = std::max(0, -d_min);  // lets r2 start at index 0 for d_min < 0
    origin = w - 1 + d_min + before;
    r2_len = w + d_min + before + padded_candidates;
    if (r2_len < origin + padded_candidates) r2_len = origin + padded_candidates;
  }
};

// The pass over a row: for every pixel, `NV` accumulator vectors (candidates
// [first, first + 8 NV)) stay in registers while the block's stumps stream past.
// f1 - f2 > threshold is the reference's test (|f1 - f2| for an absolute stump: the
// sign bit cleared); NaN on either side fails it, with or without its sign.
template <std::size_t NV>
[[gnu::always_inline]] inline void pass_over_row(const BlockTables& t, int count, int padded, int first,
                                                 std::uint32_t* tile) {
  for (int x = 0; x < t.width; ++x) {
    std::uint32_t* out = tile + static_cast<std::ptrdiff_t>(x) * padded + first;
    u32x8 acc[NV];
    for (std::size_t j = 0; j < NV; ++j) std::memcpy(&acc[j], out + j * kVectorLanes, sizeof(u32x8));
    const float* f1 = t.f1.data() + x;
    const float* r2 = t.r2.data() + (t.origin - x + first);
    for (int s = 0; s < count; ++s) {
      const float f = f1[static_cast<std::ptrdiff_t>(s) * t.width], th = t.thresholds[static_cast<std::size_t>(s)];
      const std::uint32_t as = t.a[static_cast<std::size_t>(s)], ms = t.magnitude[static_cast<std::size_t>(s)];
      const f32x8 v1 = {f, f, f, f, f, f, f, f}, threshold = {th, th, th, th, th, th, th, th};
      const u32x8 a = {as, as, as, as, as, as, as, as}, magnitude = {ms, ms, ms, ms, ms, ms, ms, ms};
      const float* row2 = r2 + static_cast<std::ptrdiff_t>(s) * t.r2_len;
      for (std::size_t j = 0; j < NV; ++j) {
        f32x8 v2;
        std::memcpy(&v2, row2 + j * kVectorLanes, sizeof(f32x8));
        const f32x8 difference = reinterpret_cast<f32x8>(reinterpret_cast<u32x8>(v1 - v2) & magnitude);
        const auto fires = reinterpret_cast<u32x8>(difference > threshold);
        acc[j] += fires & a;
      }
    }
    for (std::size_t j = 0; j < NV; ++j) std::memcpy(out + j * kVectorLanes, &acc[j], sizeof(u32x8));
  }
}

[[gnu::always_inline]] inline void passes(const BlockTables& t, int count, int padded, std::uint32_t* tile) {
  const int vectors = padded / kLanes;
  for (int v = 0; v < vectors; v += kVectorsPerPass) {
    const int first = v * kLanes;
    switch (std::min(kVectorsPerPass, vectors - v)) {
      case 1: pass_over_row<1>(t, count, padded, first, tile); break;
      case 2: pass_over_row<2>(t, count, padded, first, tile); break;
      case 3: pass_over_row<3>(t, count, padded, first, tile); break;
      case 4: pass_over_row<4>(t, count, padded, first, tile); break;
      case 5: pass_over_row<5>(t, count, padded, first, tile); break;
      case 6: pass_over_row<6>(t, count, padded, first, tile); break;
      case 7: pass_over_row<7>(t, count, padded, first, tile); break;
      default: pass_over_row<8>(t, count, padded, first, tile); break;
    }
  }
}

// The same loop compiled twice; which runs is decided once per call.
[[gnu::target("avx2")]] void passes_avx2(const BlockTables& t, int count, int padded, std::uint32_t* tile) {
  passes(t, count, padded, tile);
}
void passes_baseline(const BlockTables& t, int count, int padded, std::uint32_t* tile) {
  passes(t, count, padded, tile);
}

// Column sums over the window's rows: columns[c] = I(c, y + y1) - I(c, y + y0), so the
// sum over columns [c0, c1) of those rows is columns[c1] - columns[c0] (mod 2^32).
void column_sums(std::span<const std::uint32_t> plane, int gw, int grid_row, const StumpRow& row, std::uint32_t* columns) {
  const std::uint32_t* top = plane.data() + static_cast<std::size_t>(grid_row + row.y0) * static_cast<std::size_t>(gw + 1);
  const std::uint32_t* bottom = plane.data() + static_cast<std::size_t>(grid_row + row.y1) * static_cast<std::size_t>(gw + 1);
  for (int c = 0; c <= gw; ++c) columns[c] = bottom[c] - top[c];
}

// float(box sum) of the rectangle at every pixel of a row, NaN where it is cropped.
// column_of[x] = x / cell.
void pixel_sums(const std::uint32_t* columns, const StumpRow& row, int width, const int* column_of, float* out) {
  const box::BoxRect& r = row.spec->rect;
  std::fill(out, out + width, kMasked);
  for (int x = row.first_pixel; x <= row.last_pixel; ++x) {
    const int p = column_of[x];
    out[x] = static_cast<float>(box::box_sum_from_corners(0u, columns[p + r.x0], 0u, columns[p + r.x1]));
  }
}

// The stump's rows in grid row p1y, or false when the common window has no rows there.
bool stump_row(const StumpSpec& s, int p1y, int gw, int gh, int width, int cell, StumpRow& row) {
  row.spec = &s;
  row.y0 = std::max(s.rect.y0, -p1y);
  row.y1 = std::min(s.rect.y1, gh - p1y);
  if (row.y0 >= row.y1 || s.rect.x0 >= s.rect.x1) return false;
  row.threshold = s.threshold * static_cast<float>((s.rect.x1 - s.rect.x0) * (row.y1 - row.y0));
  // Grid columns p with the rectangle inside at p: -x0 <= p <= gw - x1.
  const int p_lo = std::max(0, -s.rect.x0), p_hi = std::min(gw - 1, gw - s.rect.x1);
  row.first_pixel = p_lo * cell;
  row.last_pixel = p_hi < p_lo ? -1 : std::min(width - 1, p_hi * cell + cell - 1);
  return true;
}

// The reference's evaluation of candidate x2 of pixel x (cropped windows), from the
// column sums: a when the stump fires, else 0 (b is added for every candidate apart).
std::uint32_t exact_fired(const StumpRow& row, const std::uint32_t* columns1, const std::uint32_t* columns2, int p1x,
                          int p1y, int p2x, int gw, int gh) {
  const StumpSpec& s = *row.spec;
  const box::BoxRect w = box::common_window(p1x, p1y, p2x, p1y, s.rect, gw, gh);
  if (box::window_is_empty(w)) return 0u;
  const box::Box b1 = box::box_at(p1x, p1y, w, gw, gh), b2 = box::box_at(p2x, p1y, w, gw, gh);
  const int sum1 = box::box_sum_from_corners(0u, columns1[b1.x0], 0u, columns1[b1.x1]);
  const int sum2 = box::box_sum_from_corners(0u, columns2[b2.x0], 0u, columns2[b2.x1]);
  return static_cast<std::uint32_t>(box::stump_value(sum1, sum2, box::box_area(b1), s.threshold, s.absolute, s.a, 0));
}

// What the border handling needs to know about the row.
struct RowGeometry {
  int width, gw, gh, cell, p1y, d_min, candidates;
  const int* column_of;  // x / cell
};

// Adds a for every candidate of the row whose window the tables masked (a rectangle
// cropped at x or at x2) and where the stump fires. Two crops cover almost all of them
// and have closed forms (p_lo..p_hi: the grid columns where the rectangle is uncropped;
// for them the reference's common_window reduces as stated); the rest, which needs
// d < 0 or a crop at both positions, takes the reference's rule directly.
void add_cropped_candidates(const StumpRow& row, const std::uint32_t* c1, const std::uint32_t* c2, const RowGeometry& g,
                            int padded, std::uint32_t* tile) {
  const box::BoxRect& r = row.spec->rect;
  const int first = row.first_pixel, last = row.last_pixel, height = row.y1 - row.y0;
  const auto a = static_cast<std::uint32_t>(row.spec->a);
  const float threshold = row.spec->threshold;
  const int* column_of = g.column_of;
  const bool absolute = row.spec->absolute;
  const auto column_sum = [](const std::uint32_t* columns, int c0, int c1_) {
    return box::box_sum_from_corners(0u, columns[c0], 0u, columns[c1_]);
  };
  // Pixels with a masked candidate: x outside [first, last], or some x2 in
  // [x - d_max, x - d_min] outside it. The others the tables covered entirely.
  const int d_max = g.d_min + g.candidates - 1;
  const int low_end = last < first ? g.width : std::min(g.width, first + std::max(0, d_max));  // pixels [0, low_end)
  const int high_begin = last < first ? g.width : std::max(low_end, std::min(last, last + g.d_min) + 1);
  for (int x = 0; x < g.width; ++x) {
    if (x == low_end) x = high_begin;
    if (x >= g.width) break;
    std::uint32_t* out = tile + static_cast<std::ptrdiff_t>(x) * padded;
    const int p1x = column_of[x];
    // Candidate k reads x2 = x - d_min - k; k_of(x2) inverts that. Inside: x2 in [0, width).
    const auto k_of = [&](int x2) { return x - g.d_min - x2; };
    const int inside_lo = std::max(0, k_of(g.width - 1)), inside_hi = std::min(g.candidates, k_of(0) + 1);
    const auto clip = [&](int lo, int hi, auto&& each) {
      for (int k = std::max(lo, inside_lo); k < std::min(hi, inside_hi); ++k) each(k, x - g.d_min - k);
    };
    const auto exact = [&](int k, int x2) {
      out[k] += exact_fired(row, c1, c2, p1x, g.p1y, column_of[x2], g.gw, g.gh);
    };
    // Left crop at x2 only (x2 left of the uncropped columns, p2x <= p1x, p1x uncropped
    // on the right): window [-p2x, r.x1), boxes [p1x - p2x, p1x + r.x1) and [0, p2x + r.x1).
    const auto left_crop = [&](int k, int x2) {
      const int p2x = column_of[x2];
      if (p2x + r.x1 <= 0) return;  // empty window
      const int s1 = column_sum(c1, p1x - p2x, p1x + r.x1), s2 = column_sum(c2, 0, p2x + r.x1);
      if (box::stump_difference(s1, s2, absolute) > threshold * static_cast<float>((p2x + r.x1) * height)) out[k] += a;
    };
    if (last < first) {  // no uncropped column at all
      clip(0, g.candidates, exact);
      continue;
    }
    const int cell_end = std::min(g.width - 1, p1x * g.cell + g.cell - 1);  // last pixel with p2x == p1x
    if (x >= first && x <= last) {
      clip(0, k_of(last), exact);                        // x2 right of the uncropped columns (d < 0)
      clip(k_of(first) + 1, g.candidates, left_crop);    // x2 left of them
    } else if (x > last) {
      // Right crop at x only (p_lo <= p2x <= p1x): window [r.x0, gw - p1x), boxes
      // [p1x + r.x0, gw) and [p2x + r.x0, p2x + gw - p1x).
      clip(0, k_of(cell_end), exact);
      clip(k_of(first) + 1, g.candidates, exact);
      const int w1 = g.gw - p1x;
      if (r.x0 >= w1) continue;  // empty window
      const int s1 = column_sum(c1, p1x + r.x0, g.gw);
      const float t = threshold * static_cast<float>((w1 - r.x0) * height);
      clip(k_of(cell_end), k_of(first) + 1, [&](int k, int x2) {
        const int p2x = column_of[x2];
        if (box::stump_difference(s1, column_sum(c2, p2x + r.x0, p2x + w1), absolute) > t) out[k] += a;
      });
    } else {
      clip(0, k_of(cell_end), exact);                    // x2 right of x's column (d < 0)
      clip(k_of(cell_end), g.candidates, left_crop);     // p2x <= p1x < p_lo
    }
  }
}

}  // namespace

bool is_stereo_range(std::span<const CandidateOffset> candidates, int& d_min) {
  if (candidates.empty()) return false;
  const int first = -candidates.front().dx;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    if (candidates[c].dy != 0 || candidates[c].dx != -first - static_cast<int>(c)) return false;
  d_min = first;
  return true;
}

void accumulate_stumps_fast_stereo(const RepresentationPair& planes, int width, int height,
                                   std::span<const StumpSpec> stumps, int d_min, int candidates, int row_begin,
                                   int row_end, std::span<std::int32_t> acc, FastCpuKernel kernel) {
  const IntegralShape& shape = planes.image1->shape;
  const int gw = shape.grid_width(), gh = shape.grid_height(), cell = planes.cell;
  const int n = candidates, padded = (n + kLanes - 1) / kLanes * kLanes;
  const bool avx2 = use_avx2(kernel);
  std::uint32_t sum_b = 0;  // every candidate inside the image gets every stump's b
  for (const StumpSpec& s : stumps) sum_b += static_cast<std::uint32_t>(s.b);

  const int workers = static_cast<int>(std::min<unsigned>(worker_count(), static_cast<unsigned>(std::max(1, row_end - row_begin))));
  parallel_for(0, workers, [&](std::ptrdiff_t worker) {
    const int lo = row_begin + (row_end - row_begin) * static_cast<int>(worker) / workers;
    const int hi = row_begin + (row_end - row_begin) * (static_cast<int>(worker) + 1) / workers;
    BlockTables t;
    t.prepare(width, d_min, padded);
    t.rows.resize(kStumpBlock);
    t.f1.resize(kStumpBlock * static_cast<std::size_t>(width));
    t.r2.resize(kStumpBlock * static_cast<std::size_t>(t.r2_len));
    t.thresholds.resize(kStumpBlock);
    t.a.resize(kStumpBlock);
    t.magnitude.resize(kStumpBlock);
    t.columns1.resize(kStumpBlock * static_cast<std::size_t>(gw + 1));
    t.columns2.resize(kStumpBlock * static_cast<std::size_t>(gw + 1));
    std::vector<float> sums2(static_cast<std::size_t>(width));
    std::vector<int> column_of(static_cast<std::size_t>(width));  // x / cell, without a division per use
    for (int x = 0; x < width; ++x) column_of[static_cast<std::size_t>(x)] = x / cell;
    std::vector<std::uint32_t> tile(static_cast<std::size_t>(width) * static_cast<std::size_t>(padded));

    for (int y = lo; y < hi; ++y) {
      const int p1y = y / cell;
      std::fill(tile.begin(), tile.end(), 0u);
      for (std::size_t block = 0; block < stumps.size(); block += kStumpBlock) {
        int count = 0;
        for (std::size_t i = block; i < std::min(stumps.size(), block + kStumpBlock); ++i) {
          StumpRow& row = t.rows[static_cast<std::size_t>(count)];
          if (!stump_row(stumps[i], p1y, gw, gh, width, cell, row)) continue;  // only b in this row
          const auto k = static_cast<std::size_t>(count++);
          std::uint32_t* c1 = t.columns1.data() + k * static_cast<std::size_t>(gw + 1);
          std::uint32_t* c2 = t.columns2.data() + k * static_cast<std::size_t>(gw + 1);
          column_sums(planes.image1->plane(static_cast<int>(stumps[i].channel)), gw, p1y, row, c1);
          column_sums(planes.image2->plane(static_cast<int>(stumps[i].channel)), gw, p1y, row, c2);
          pixel_sums(c1, row, width, column_of.data(), t.f1.data() + k * static_cast<std::size_t>(width));
          // r2[j] is x2 = origin - d_min - j: NaN, then the row reversed, then NaN.
          float* r2 = t.r2.data() + k * static_cast<std::size_t>(t.r2_len);
          const int last = t.origin - d_min;  // index of x2 = 0
          std::fill(r2, r2 + t.r2_len, kMasked);
          pixel_sums(c2, row, width, column_of.data(), sums2.data());
          for (int x2 = std::max(0, last - t.r2_len + 1); x2 <= std::min(width - 1, last); ++x2)
            r2[last - x2] = sums2[static_cast<std::size_t>(x2)];
          t.thresholds[k] = row.threshold;
          t.a[k] = static_cast<std::uint32_t>(stumps[i].a);
          t.magnitude[k] = stumps[i].absolute ? 0x7fffffffu : 0xffffffffu;
        }
        if (count == 0) continue;
        if (avx2)
          passes_avx2(t, count, padded, tile.data());
        else
          passes_baseline(t, count, padded, tile.data());

        // Candidates the tables masked: a cropped rectangle at x or at x2.
        for (int k = 0; k < count; ++k)
          add_cropped_candidates(t.rows[static_cast<std::size_t>(k)],
                                 t.columns1.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(gw + 1),
                                 t.columns2.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(gw + 1),
                                 RowGeometry{width, gw, gh, cell, p1y, d_min, n, column_of.data()}, padded, tile.data());
      }
      std::int32_t* out = acc.data() + static_cast<std::size_t>(y - row_begin) * static_cast<std::size_t>(width) *
                                           static_cast<std::size_t>(n);
      for (int x = 0; x < width; ++x) {
        const int inside_lo = std::max(0, x - d_min - width + 1), inside_hi = std::min(n, x - d_min + 1);
        const std::uint32_t* from = tile.data() + static_cast<std::size_t>(x) * static_cast<std::size_t>(padded);
        std::int32_t* to = out + static_cast<std::size_t>(x) * static_cast<std::size_t>(n);
        for (int c = inside_lo; c < inside_hi; ++c) to[c] = wrapping_add(to[c], static_cast<std::int32_t>(from[c] + sum_b));
      }
    }
  });
  static_cast<void>(height);
}

}  // namespace matchboost
