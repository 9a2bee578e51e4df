#pragma once
// What a batch run tells its user and leaves for later analysis: a progress bar on a
// terminal (pairs done, pixels/s, ETA) or one plain line per pair otherwise, every failure
// on stderr with its manifest line and reason, and a JSON-lines log with one object per
// pair (stage timings, device, result, seconds since the start) between a "start" and an
// "end" object.

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace matchboost::batch {

enum class PairResult { done, skipped, failed };
const char* pair_result_name(PairResult result);  // "done", "skipped", "failed"

struct PairReport {
  int line = 0;
  std::string name;
  PairResult result = PairResult::done;
  std::string reason;   // skipped: "already done"; failed: what is wrong
  int worker = 0;
  std::string device;   // the device's description, or the CPU path's name
  int width = 0, height = 0;
  // Stage wall times, milliseconds: the completion check, decoding both images, the
  // representation stacks, the cost volume, writing and checksumming the outputs.
  double check_ms = 0.0, read_ms = 0.0, features_ms = 0.0, volume_ms = 0.0, write_ms = 0.0;
  long long pixels() const { return static_cast<long long>(width) * height; }
};

struct BatchTotals {
  int done = 0, skipped = 0, failed = 0;
  long long pixels = 0;  // of the pairs done
  double wall_s = 0.0;
  double prepare_ms = 0.0, volume_ms = 0.0, write_ms = 0.0;  // summed over pairs done
  int workers = 1;
  // How much of the preparation (completion check, decoding, stacks) ran while a cost
  // volume was being evaluated or written: (sum of stage times - workers x wall) / sum of
  // preparation times, 0 with no overlap, 1 when all of it was hidden.
  double overlap() const;
};

// Appends JSON lines to a file: one write(2) per line, so a killed run leaves whole lines
// (but for the one being written). std::runtime_error naming the file if it cannot.
class RunLog {
 public:
  explicit RunLog(const std::string& path);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;
  void append(const std::string& json_object);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// Thread-safe: workers report pairs as they finish.
class BatchReporter {
 public:
  // `pairs`: the pairs this shard takes; `terminal`: draw a progress bar on `out`;
  // `position_label`: what PairReport::line counts ("line" of a manifest, "pair" of a
  // dataset listing), as failures name it.
  BatchReporter(RunLog& log, int pairs, bool terminal, std::string position_label = "line", std::FILE* out = stdout,
                std::FILE* errors = stderr);
  void start(const std::string& start_json);
  void pair(const PairReport& report);
  // Writes the "end" object (with `end_json` members) and the summary line.
  BatchTotals finish(const std::string& end_json_members, int workers);

 private:
  void draw_bar();

  std::mutex mutex_;
  RunLog& log_;
  int pairs_;
  bool terminal_;
  std::string position_label_;
  std::FILE* out_;
  std::FILE* errors_;
  BatchTotals totals_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace matchboost::batch
