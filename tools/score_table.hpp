#pragma once
// The accuracy table of `matchboost eval` and `matchboost stereo --truth`: one row per
// (pair, method) printed as it comes, summary rows per method, and the same rows as JSON
// Lines (one object per row) written atomically at the end.
#include <string>
#include <vector>

namespace matchboost::tools {

struct ScoreColumn {
  std::string name;      // the header and the JSON key
  bool percent = false;  // a fraction, printed x 100
  bool shown = true;     // false: kept (rows still give it a value) but neither printed nor written
};

class ScoreTable {
 public:
  ScoreTable(std::string mode, std::vector<ScoreColumn> columns);

  void print_header() const;
  // Prints and keeps one row; `values` has one value per column (NaN: not defined,
  // printed "-", null in JSON); milliseconds < 0: not timed.
  void add(const std::string& pair, const std::string& method, const std::vector<double>& values, double milliseconds);
  // The mean of each column over the rows of `method` added so far (NaN values skipped).
  std::vector<double> means(const std::string& method) const;
  // The methods in the order of their first row.
  std::vector<std::string> methods() const;
  // A summary row ("mean", "pooled") for `method`, printed after a rule.
  void add_summary(const std::string& label, const std::string& method, const std::vector<double>& values);
  // Writes every row as JSON Lines to `path` (temporary file, then rename).
  void write_json_lines(const std::string& path) const;

 private:
  struct Row {
    std::string pair, method;
    std::vector<double> values;
    double milliseconds;
    bool summary;
  };
  void print(const Row& row) const;
  std::size_t shown_columns() const;

  std::string mode_;
  std::vector<ScoreColumn> columns_;
  std::vector<Row> rows_;
  bool rule_printed_ = false;
};

}  // namespace matchboost::tools
