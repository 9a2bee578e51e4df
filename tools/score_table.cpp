#include "tools/score_table.hpp"

#include "host/io/atomic_file.hpp"
#include "host/io/json_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <stdexcept>

namespace matchboost::tools {

namespace {

constexpr int kPairWidth = 28, kMethodWidth = 14, kValueWidth = 9;  // methods up to "model_crf_flat"

}  // namespace

ScoreTable::ScoreTable(std::string mode, std::vector<ScoreColumn> columns) : mode_(std::move(mode)), columns_(std::move(columns)) {}

std::size_t ScoreTable::shown_columns() const {
  return static_cast<std::size_t>(std::count_if(columns_.begin(), columns_.end(), [](const ScoreColumn& c) { return c.shown; }));
}

void ScoreTable::print_header() const {
  std::printf("%-*s %-*s", kPairWidth, "pair", kMethodWidth, "method");
  for (const ScoreColumn& c : columns_)
    if (c.shown) std::printf(" %*s", kValueWidth, (c.name + (c.percent ? "%" : "")).c_str());
  std::printf(" %*s\n", kValueWidth, "ms");
  std::fflush(stdout);
}

void ScoreTable::print(const Row& row) const {
  std::printf("%-*s %-*s", kPairWidth, row.pair.c_str(), kMethodWidth, row.method.c_str());
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (!columns_[i].shown) continue;
    const double v = row.values[i];
    if (std::isnan(v)) std::printf(" %*s", kValueWidth, "-");
    else std::printf(" %*.*f", kValueWidth, columns_[i].percent ? 2 : 3, columns_[i].percent ? 100.0 * v : v);
  }
  if (row.milliseconds < 0) std::printf(" %*s\n", kValueWidth, "");
  else std::printf(" %*.0f\n", kValueWidth, row.milliseconds);
  std::fflush(stdout);
}

void ScoreTable::add(const std::string& pair, const std::string& method, const std::vector<double>& values, double milliseconds) {
  if (values.size() != columns_.size()) throw std::logic_error("ScoreTable::add: one value per column expected");
  rows_.push_back({pair, method, values, milliseconds, false});
  print(rows_.back());
}

std::vector<double> ScoreTable::means(const std::string& method) const {
  std::vector<double> sum(columns_.size(), 0.0);
  std::vector<int> count(columns_.size(), 0);
  for (const Row& r : rows_) {
    if (r.summary || r.method != method) continue;
    for (std::size_t i = 0; i < columns_.size(); ++i)
      if (!std::isnan(r.values[i])) {
        sum[i] += r.values[i];
        ++count[i];
      }
  }
  for (std::size_t i = 0; i < sum.size(); ++i) sum[i] = count[i] == 0 ? std::nan("") : sum[i] / count[i];
  return sum;
}

std::vector<std::string> ScoreTable::methods() const {
  std::vector<std::string> out;
  for (const Row& r : rows_)
    if (!r.summary && std::find(out.begin(), out.end(), r.method) == out.end()) out.push_back(r.method);
  return out;
}

void ScoreTable::add_summary(const std::string& label, const std::string& method, const std::vector<double>& values) {
  if (values.size() != columns_.size()) throw std::logic_error("ScoreTable::add_summary: one value per column expected");
  if (!rule_printed_) {
    std::printf("%s\n", std::string(kPairWidth + kMethodWidth + 2 + (shown_columns() + 1) * (kValueWidth + 1), '-').c_str());
    rule_printed_ = true;
  }
  rows_.push_back({label, method, values, -1.0, true});
  print(rows_.back());
}

void ScoreTable::write_json_lines(const std::string& path) const {
  std::string text;
  for (const Row& r : rows_) {
    JsonObject o;
    o.add("mode", mode_).add(r.summary ? "summary" : "pair", r.pair).add("method", r.method);
    for (std::size_t i = 0; i < columns_.size(); ++i)
      if (columns_[i].shown) o.add(columns_[i].name, r.values[i]);
    if (r.milliseconds >= 0) o.add("ms", r.milliseconds);
    text += o.str() + "\n";
  }
  io::write_file_atomically(path, std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace matchboost::tools
