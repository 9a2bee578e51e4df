#pragma once
// One measured (stage, path) of `matchboost bench`, and how rows are printed: a table
// with each row's speed relative to the reference row of the same stage, or JSON Lines,
// one object per row.

#include <string>
#include <vector>

namespace matchboost::tools {

struct BenchRow {
  std::string stage;    // "integral", "texton", "sift", "ltp", "selfsim", "assign"
  std::string variant;  // what was measured within the stage, e.g. "grid 512 ch"; may be empty
  // "reference" (kernels_ref/), "cpu" (a CPU-only stage, or the fast CPU path), "vulkan"
  // (wall time on the device) or "vulkan_kernels" (GPU timestamps of its kernels)
  std::string path;
  double ms = 0.0;
  long long pixels = 0;  // image pixels processed in `ms`
  double bytes = 0.0;    // bytes read and written, where meaningful (0: not reported)
  std::string extra_json;  // further "key":value pairs, comma-separated, or empty
  // Where they apply (0: not reported): the (pixel, candidate) pairs scored and the stump
  // evaluations made in `ms`, printed and written as rates per second.
  double candidates = 0.0;
  double stump_evaluations = 0.0;
};

// The row as one JSON object; `common` ("key":value pairs, e.g. the device and image
// size) is included first.
std::string row_json(const BenchRow& row, const std::string& common);
void print_rows(const std::vector<BenchRow>& rows);

// Median of a non-empty sample.
double median(std::vector<double> values);

}  // namespace matchboost::tools
