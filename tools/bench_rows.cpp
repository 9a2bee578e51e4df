#include "tools/bench_rows.hpp"

#include "host/io/json_writer.hpp"

#include <algorithm>
#include <cstdio>

namespace matchboost::tools {

std::string row_json(const BenchRow& row, const std::string& common) {
  JsonObject o;
  o.add("stage", row.stage);
  if (!row.variant.empty()) o.add("variant", row.variant);
  o.add("path", row.path).add("ms", row.ms).add("pixels", row.pixels);
  o.add("pixels_per_s", static_cast<double>(row.pixels) / (row.ms * 1e-3));
  if (row.bytes > 0.0) o.add("gb_per_s", row.bytes / (row.ms * 1e-3) / 1e9);
  if (row.candidates > 0.0) o.add("candidates_per_s", row.candidates / (row.ms * 1e-3));
  if (row.stump_evaluations > 0.0) o.add("stump_evals_per_s", row.stump_evaluations / (row.ms * 1e-3));
  std::string json = o.str();
  if (!row.extra_json.empty()) json.insert(json.size() - 1, "," + row.extra_json);
  if (!common.empty()) json.insert(1, common + ",");
  return json;
}

namespace {

// "-" where a rate does not apply.
std::string rate_text(double count, double ms) {
  if (!(count > 0.0) || !(ms > 0.0)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", count / (ms * 1e-3));
  return text;
}

}  // namespace

void print_rows(const std::vector<BenchRow>& rows) {
  std::printf("%-10s %-24s %-15s %10s %11s %11s %11s %8s %8s\n", "stage", "variant", "path", "ms", "pixels/s",
              "cand/s", "stumps/s", "GB/s", "vs ref");
  for (const BenchRow& row : rows) {
    const auto cpu = std::find_if(rows.begin(), rows.end(), [&](const BenchRow& r) {
      return r.stage == row.stage && r.variant == row.variant && (r.path == "reference" || r.path == "cpu");
    });
    char gbs[16] = "-", ratio[16] = "-";
    if (row.bytes > 0.0) std::snprintf(gbs, sizeof gbs, "%.3f", row.bytes / (row.ms * 1e-3) / 1e9);
    if (cpu != rows.end() && row.ms > 0.0 && cpu->ms > 0.0) {
      // Rates per pixel, not times: a reference may have been timed on part of the image.
      const bool per_pixel = row.pixels > 0 && cpu->pixels > 0;
      const double speedup = per_pixel ? (static_cast<double>(row.pixels) / row.ms) / (static_cast<double>(cpu->pixels) / cpu->ms)
                                       : cpu->ms / row.ms;
      std::snprintf(ratio, sizeof ratio, "%.2fx", speedup);
    }
    std::printf("%-10s %-24s %-15s %10.1f %11s %11s %11s %8s %8s\n", row.stage.c_str(), row.variant.c_str(),
                row.path.c_str(), row.ms, rate_text(static_cast<double>(row.pixels), row.ms).c_str(),
                rate_text(row.candidates, row.ms).c_str(), rate_text(row.stump_evaluations, row.ms).c_str(), gbs, ratio);
  }
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace matchboost::tools
