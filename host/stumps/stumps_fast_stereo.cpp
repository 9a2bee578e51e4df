#include "host/stumps/stumps_fast_stereo.hpp"

#include "util/parallel.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

// The vector helpers of the crop runs take and return 256-bit vectors, which in the
// baseline ISA draws GCC's ABI note (reported at the end of the file, so it cannot be
// scoped); they are always inlined, so no vector crosses a call.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace matchboost {

namespace {

constexpr int kVectorsPerPass = 8;      // accumulator vectors one pass keeps in registers
constexpr std::size_t kStumpBlock = 32; // stumps whose tables are built before a pass over a row

using f32x8 = float __attribute__((vector_size(32)));
using u32x8 = std::uint32_t __attribute__((vector_size(32)));
using i32x8 = std::int32_t __attribute__((vector_size(32)));
constexpr std::size_t kVectorLanes = sizeof(u32x8) / sizeof(std::uint32_t);
constexpr int kLanes = static_cast<int>(kVectorLanes);

constexpr float kMasked = std::numeric_limits<float>::quiet_NaN();
// Entries either side of the crop tables' x2 range: a vector of candidates that
// straddles the end of a run reads up to 7 of them (masked).
constexpr int kCropPad = kLanes;

// One stump in one row: its rectangle cropped to the rows both positions share.
struct StumpRow {
  const StumpSpec* spec = nullptr;
  int y0 = 0, y1 = 0;        // the rows of the common window, relative to the pixel's grid row
  float threshold = 0.0f;    // spec->threshold * area of the window where no column is cropped
  int first_pixel = 0;       // pixels (of either image) whose grid column has the rectangle uncropped:
  int last_pixel = -1;       // [first_pixel, last_pixel], empty when last < first
};

// One stump's tables for the candidates a border crops (see add_cropped_candidates):
// left2, left_threshold and right2 are indexed by kCropPad + width - 1 - x2, shift1 and
// shift2 by candidate.
struct CropTables {
  float* left2;             // x2 cropped on the left: float(image 2's sum over [0, p2x + x1)), NaN if empty
  float* left_threshold;    // ... and threshold * area of that window
  std::uint32_t* right2;    // column sum of image 2 at p2x + x0
  std::uint32_t* shift1;    // column sum of image 1 at p1x - p2x
  std::uint32_t* shift2;    // column sum of image 2 at gw - (p1x - p2x)
};

// Tables of a block of stumps for one row. r2 holds image 2's box sums reversed and
// padded so that candidate k of pixel x reads r2[origin - x + k], the sum at
// x2 = x - d_min - k (so r2[j] is x2 = origin - d_min - j), NaN outside the image: the
// candidates of a pixel read ascending memory.
struct BlockTables {
  int width = 0, r2_len = 0, origin = 0, zero2 = 0;  // r2[zero2]: x2 = 0
  std::vector<StumpRow> rows;
  std::vector<float> f1, r2, thresholds;
  std::vector<std::uint32_t> a;
  std::vector<std::uint32_t> magnitude;  // per stump: ANDed into the difference, clears the sign of absolute stumps
  std::vector<std::uint32_t> columns1, columns2;  // [stump][grid column]: sums over the window's rows

  void prepare(int w, int d_min, int padded_candidates) {
    width = w;
    const int before = std::max(0, -d_min);  // lets r2 start at index 0 for d_min < 0
    origin = w - 1 + d_min + before;
    zero2 = origin - d_min;
    // Every x2 of the image has an entry (the pixel sums are written whole), and so has
    // every candidate of every pixel.
    r2_len = std::max({w + d_min + before + padded_candidates, origin + padded_candidates, zero2 + 1});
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

// float(box sum) of the rectangle at every pixel x of a row, NaN where it is cropped,
// written to out[step * x] (step -1: image 2's reversed table).
void pixel_sums(const std::uint32_t* columns, const StumpRow& row, int width, float* out, std::ptrdiff_t step) {
  const box::BoxRect& r = row.spec->rect;
  const int first = std::min(width, row.first_pixel), last = row.last_pixel;
  for (int x = 0; x < first; ++x) out[step * x] = kMasked;
  for (int x = std::max(first, last + 1); x < width; ++x) out[step * x] = kMasked;
  for (int x = first; x <= last; ++x)
    out[step * x] = static_cast<float>(box::box_sum_from_corners(0u, columns[x + r.x0], 0u, columns[x + r.x1]));
}

// The stump's rows in grid row p1y, or false when the common window has no rows there.
bool stump_row(const StumpSpec& s, int p1y, int gw, int gh, StumpRow& row) {
  row.spec = &s;
  row.y0 = std::max(s.rect.y0, -p1y);
  row.y1 = std::min(s.rect.y1, gh - p1y);
  if (row.y0 >= row.y1 || s.rect.x0 >= s.rect.x1) return false;
  row.threshold = s.threshold * static_cast<float>((s.rect.x1 - s.rect.x0) * (row.y1 - row.y0));
  // Pixels p with the rectangle inside at p: -x0 <= p <= gw - x1.
  const int p_lo = std::max(0, -s.rect.x0), p_hi = std::min(gw - 1, gw - s.rect.x1);
  row.first_pixel = p_lo;
  row.last_pixel = p_hi < p_lo ? -1 : p_hi;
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
  int width, gw, gh, p1y, d_min, candidates;
};

// The lanes of the vector of candidates [base, base + 8) that lie in [lo, hi).
[[gnu::always_inline]] inline u32x8 lane_mask(int base, int lo, int hi) {
  const i32x8 k = i32x8{0, 1, 2, 3, 4, 5, 6, 7} + base;
  const i32x8 low = {lo, lo, lo, lo, lo, lo, lo, lo}, high = {hi, hi, hi, hi, hi, hi, hi, hi};
  return reinterpret_cast<u32x8>((k >= low) & (k < high));
}

[[gnu::always_inline]] inline u32x8 broadcast(std::uint32_t v) { return u32x8{v, v, v, v, v, v, v, v}; }
[[gnu::always_inline]] inline f32x8 broadcast(float v) { return f32x8{v, v, v, v, v, v, v, v}; }

template <typename T>
[[gnu::always_inline]] inline T load(const void* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// The test of a vector of candidates (float(S1) - float(S2), |.| by clearing the sign
// for an absolute stump, > threshold), as a lane mask.
[[gnu::always_inline]] inline u32x8 fires(f32x8 f1, f32x8 f2, u32x8 magnitude, f32x8 threshold) {
  const f32x8 difference = reinterpret_cast<f32x8>(reinterpret_cast<u32x8>(f1 - f2) & magnitude);
  return reinterpret_cast<u32x8>(difference > threshold);
}

[[gnu::always_inline]] inline f32x8 to_float(u32x8 sums) {
  return __builtin_convertvector(reinterpret_cast<i32x8>(sums), f32x8);  // float(int(.)), as the reference
}

// One pixel's candidates [lo, hi) whose x2 the left border crops while x is uncropped
// on the right (see add_cropped_candidates): the sum at x over columns
// [p1x - p2x, p1x + x1) is end1 - shift1[k], image 2's sum left2[k], the threshold
// left_threshold[k] (which depend on x2 alone; NaN where the window is empty). lo < hi;
// the vectors read at most 7 entries beyond the run either side.
[[gnu::always_inline]] inline void left_crop_run(const CropTables& c, std::ptrdiff_t reversed, std::uint32_t end1, u32x8 magnitude, u32x8 a, int lo, int hi,
                                                 std::uint32_t* out) {
  const u32x8 end = broadcast(end1);
  for (int k = lo & ~(kLanes - 1); k < hi; k += kLanes) {
    const f32x8 f1 = to_float(end - load<u32x8>(c.shift1 + k));
    const u32x8 hit = fires(f1, load<f32x8>(c.left2 + reversed + k), magnitude, load<f32x8>(c.left_threshold + reversed + k));
    u32x8 acc = load<u32x8>(out + k);
    acc += hit & lane_mask(k, lo, hi) & a;
    std::memcpy(out + k, &acc, sizeof(acc));
  }
}

// One pixel's candidates [lo, hi) where x is cropped by the right border and x2 is
// not: the window [x0, gw - p1x), so image 1's sum is fixed (f1) and image 2's is
// shift2[k] - right2[k], the columns [p2x + x0, gw - (p1x - p2x)).
[[gnu::always_inline]] inline void right_crop_run(const CropTables& c, std::ptrdiff_t reversed, float f1, float threshold, u32x8 magnitude, u32x8 a, int lo, int hi,
                                                  std::uint32_t* out) {
  const f32x8 v1 = broadcast(f1), t = broadcast(threshold);
  for (int k = lo & ~(kLanes - 1); k < hi; k += kLanes) {
    const f32x8 f2 = to_float(load<u32x8>(c.shift2 + k) - load<u32x8>(c.right2 + reversed + k));
    u32x8 acc = load<u32x8>(out + k);
    acc += fires(v1, f2, magnitude, t) & lane_mask(k, lo, hi) & a;
    std::memcpy(out + k, &acc, sizeof(acc));
  }
}

// Adds a for every candidate of the row whose window the tables masked (a rectangle
// cropped at x or at x2) and where the stump fires. Two crops cover almost all of them
// and run as vectors over contiguous candidates (p_lo..p_hi: the grid columns where the
// rectangle is uncropped; for them the reference's common_window reduces as stated);
// the rest, which needs d < 0 or a crop at both positions, takes the reference's rule
// one candidate at a time.
[[gnu::always_inline]] inline void add_cropped_candidates(const StumpRow& row, const std::uint32_t* c1,
                                                          const std::uint32_t* c2, const CropTables& crop,
                                                          const RowGeometry& g, int padded, std::uint32_t* tile) {
  const box::BoxRect& r = row.spec->rect;
  const int first = row.first_pixel, last = row.last_pixel, height = row.y1 - row.y0;
  const u32x8 a = broadcast(static_cast<std::uint32_t>(row.spec->a));
  const u32x8 magnitude = broadcast(row.spec->absolute ? 0x7fffffffu : 0xffffffffu);
  // Pixels with a masked candidate: x outside [first, last], or some x2 in
  // [x - d_max, x - d_min] outside it. The others the tables covered entirely.
  const int d_max = g.d_min + g.candidates - 1;
  const int low_end = last < first ? g.width : std::min(g.width, first + std::max(0, d_max));  // pixels [0, low_end)
  const int high_begin = last < first ? g.width : std::max(low_end, std::min(last, last + g.d_min) + 1);
  for (int x = 0; x < g.width; ++x) {
    if (x == low_end) x = high_begin;
    if (x >= g.width) break;
    std::uint32_t* out = tile + static_cast<std::ptrdiff_t>(x) * padded;
    const int p1x = x;
    // Candidate k reads x2 = x - d_min - k; k_of(x2) inverts that. Inside: x2 in [0, width).
    const int k_of0 = x - g.d_min;  // k_of(0)
    const int inside_lo = std::max(0, k_of0 - (g.width - 1)), inside_hi = std::min(g.candidates, k_of0 + 1);
    const auto exact = [&](int lo, int hi) {
      for (int k = std::max(lo, inside_lo); k < std::min(hi, inside_hi); ++k)
        out[k] += exact_fired(row, c1, c2, p1x, g.p1y, x - g.d_min - k, g.gw, g.gh);
    };
    if (last < first) {  // no uncropped column at all
      exact(0, g.candidates);
      continue;
    }
    // The crop tables' entry of candidate 0, reversed by x2.
    const std::ptrdiff_t reversed = kCropPad + g.width - 1 - k_of0;
    if (x <= last) {
      // d < 0: x2 right of the uncropped columns, or (x cropped) right of x.
      exact(0, k_of0 - (x >= first ? last : x));
      // Left crop at x2 (p2x < p_lo, p2x <= p1x <= p_hi): window [-p2x, x1), boxes
      // [p1x - p2x, p1x + x1) and [0, p2x + x1).
      const int lo = std::max(inside_lo, k_of0 - std::min(first - 1, x));
      if (p1x + r.x1 > 0 && lo < inside_hi)  // else every window is empty (p2x + x1 <= p1x + x1 <= 0)
        left_crop_run(crop, reversed, c1[p1x + r.x1], magnitude, a, lo, inside_hi, out);
    } else {
      exact(0, k_of0 - x);                     // d < 0
      exact(k_of0 - first + 1, g.candidates);  // x2 cropped too (left of the uncropped columns)
      // Right crop at x only (p_lo <= p2x <= p1x): window [x0, gw - p1x), boxes
      // [p1x + x0, gw) and [p2x + x0, p2x + gw - p1x).
      const int w1 = g.gw - p1x;
      if (r.x0 >= w1) continue;  // empty window
      const float f1 = static_cast<float>(box::box_sum_from_corners(0u, c1[p1x + r.x0], 0u, c1[g.gw]));
      const float t = row.spec->threshold * static_cast<float>((w1 - r.x0) * height);
      const int lo = std::max(inside_lo, k_of0 - x), hi = std::min(inside_hi, k_of0 - first + 1);
      if (lo < hi) right_crop_run(crop, reversed, f1, t, magnitude, a, lo, hi, out);
    }
  }
}

// The same loops compiled twice, like passes.
[[gnu::target("avx2")]] void cropped_avx2(const StumpRow& row, const std::uint32_t* c1, const std::uint32_t* c2,
                                          const CropTables& crop, const RowGeometry& g, int padded, std::uint32_t* tile) {
  add_cropped_candidates(row, c1, c2, crop, g, padded, tile);
}
void cropped_baseline(const StumpRow& row, const std::uint32_t* c1, const std::uint32_t* c2, const CropTables& crop,
                      const RowGeometry& g, int padded, std::uint32_t* tile) {
  add_cropped_candidates(row, c1, c2, crop, g, padded, tile);
}

// A stump's crop tables in a row (see left_crop_run, right_crop_run). `shifts[i]` is
// x - x2 of candidate i (its disparity), clamped to the row.
void crop_tables(const StumpRow& row, const std::uint32_t* c1, const std::uint32_t* c2, const RowGeometry& g,
                 const int* shifts, int shift_count, CropTables& crop) {
  for (int i = 0; i < shift_count; ++i) {
    crop.shift1[i] = c1[shifts[i]];
    crop.shift2[i] = c2[g.gw - shifts[i]];
  }
  const int first = row.first_pixel, last = row.last_pixel;
  if (last < first) return;
  const box::BoxRect& r = row.spec->rect;
  const int height = row.y1 - row.y0;
  const auto reversed = [&](int x2) { return static_cast<std::ptrdiff_t>(kCropPad + g.width - 1 - x2); };
  for (int x2 = 0; x2 < first; ++x2) {  // x2 cropped on the left: window [-p2x, x1)
    const int w = x2 + r.x1;
    crop.left2[reversed(x2)] = w > 0 ? static_cast<float>(box::box_sum_from_corners(0u, c2[0], 0u, c2[w])) : kMasked;
    crop.left_threshold[reversed(x2)] = row.spec->threshold * static_cast<float>(w * height);
  }
  // x2 uncropped, read by right-cropped pixels x > last: x2 >= x - d_max > last - d_max.
  for (int x2 = std::max(first, last + 1 - std::max(0, g.d_min + g.candidates - 1)); x2 < g.width; ++x2)
    crop.right2[reversed(x2)] = c2[std::clamp(x2 + r.x0, 0, g.gw)];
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
  const int gw = shape.grid_width(), gh = shape.grid_height();
  if (planes.cell != 1 || gw != width || gh != height)
    throw std::invalid_argument("stumps (stereo): runs on integral images at pixel resolution (cell 1) of the image's size");
  const int n = candidates, padded = (n + kLanes - 1) / kLanes * kLanes;
  const bool avx2 = use_avx2(kernel);
  std::uint32_t sum_b = 0;  // every candidate inside the image gets every stump's b
  for (const StumpSpec& s : stumps) sum_b += static_cast<std::uint32_t>(s.b);

  // x - x2 of the candidates (see crop_tables); x - x2 < 0 is never read.
  const int shift_len = padded;
  std::vector<int> shifts(static_cast<std::size_t>(shift_len));
  for (int i = 0; i < shift_len; ++i) shifts[static_cast<std::size_t>(i)] = std::clamp(d_min + i, 0, gw);

  const int workers = static_cast<int>(std::min<unsigned>(worker_count(), static_cast<unsigned>(std::max(1, row_end - row_begin))));
  parallel_for(0, workers, [&](std::ptrdiff_t worker) {
    const int lo = row_begin + (row_end - row_begin) * static_cast<int>(worker) / workers;
    const int hi = row_begin + (row_end - row_begin) * (static_cast<int>(worker) + 1) / workers;
    BlockTables t;
    t.prepare(width, d_min, padded);
    const auto columns = static_cast<std::size_t>(gw + 1), crop_len = static_cast<std::size_t>(width + 2 * kCropPad);
    t.rows.resize(kStumpBlock);
    t.f1.resize(kStumpBlock * static_cast<std::size_t>(width));
    t.r2.assign(kStumpBlock * static_cast<std::size_t>(t.r2_len), kMasked);  // beyond the image: NaN for good
    t.thresholds.resize(kStumpBlock);
    t.a.resize(kStumpBlock);
    t.magnitude.resize(kStumpBlock);
    t.columns1.resize(kStumpBlock * columns);
    t.columns2.resize(kStumpBlock * columns);
    std::vector<float> left2(kStumpBlock * crop_len), left_threshold(kStumpBlock * crop_len);
    std::vector<std::uint32_t> right2(kStumpBlock * crop_len), shift1(kStumpBlock * static_cast<std::size_t>(shift_len)),
        shift2(kStumpBlock * static_cast<std::size_t>(shift_len));
    std::vector<CropTables> crops(kStumpBlock);
    for (std::size_t k = 0; k < kStumpBlock; ++k)
      crops[k] = {left2.data() + k * crop_len, left_threshold.data() + k * crop_len, right2.data() + k * crop_len,
                  shift1.data() + k * static_cast<std::size_t>(shift_len), shift2.data() + k * static_cast<std::size_t>(shift_len)};
    std::vector<std::uint32_t> tile(static_cast<std::size_t>(width) * static_cast<std::size_t>(padded));

    for (int y = lo; y < hi; ++y) {
      const int p1y = y;
      const RowGeometry geometry{width, gw, gh, p1y, d_min, n};
      std::fill(tile.begin(), tile.end(), 0u);
      for (std::size_t block = 0; block < stumps.size(); block += kStumpBlock) {
        int count = 0;
        for (std::size_t i = block; i < std::min(stumps.size(), block + kStumpBlock); ++i) {
          StumpRow& row = t.rows[static_cast<std::size_t>(count)];
          if (!stump_row(stumps[i], p1y, gw, gh, row)) continue;  // only b in this row
          const auto k = static_cast<std::size_t>(count++);
          std::uint32_t* c1 = t.columns1.data() + k * columns;
          std::uint32_t* c2 = t.columns2.data() + k * columns;
          column_sums(planes.image1->plane(static_cast<int>(stumps[i].channel)), gw, p1y, row, c1);
          column_sums(planes.image2->plane(static_cast<int>(stumps[i].channel)), gw, p1y, row, c2);
          pixel_sums(c1, row, width, t.f1.data() + k * static_cast<std::size_t>(width), 1);
          // r2[j] is x2 = zero2 - j: NaN, then the row reversed, then NaN.
          pixel_sums(c2, row, width, t.r2.data() + k * static_cast<std::size_t>(t.r2_len) + t.zero2, -1);
          crop_tables(row, c1, c2, geometry, shifts.data(), shift_len, crops[k]);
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
        for (std::size_t k = 0; k < static_cast<std::size_t>(count); ++k) {
          const std::uint32_t* c1 = t.columns1.data() + k * columns;
          const std::uint32_t* c2 = t.columns2.data() + k * columns;
          if (avx2)
            cropped_avx2(t.rows[k], c1, c2, crops[k], geometry, padded, tile.data());
          else
            cropped_baseline(t.rows[k], c1, c2, crops[k], geometry, padded, tile.data());
        }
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
}

}  // namespace matchboost
