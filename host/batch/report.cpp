#include "host/batch/report.hpp"

#include "host/io/json_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace matchboost::batch {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string duration_text(double seconds) {
  const long long s = static_cast<long long>(seconds + 0.5);
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof text, "%lldh%02lldm", s / 3600, s / 60 % 60);
  else std::snprintf(text, sizeof text, "%lldm%02llds", s / 60, s % 60);
  return text;
}

}  // namespace

const char* pair_result_name(PairResult result) {
  switch (result) {
    case PairResult::done: return "done";
    case PairResult::skipped: return "skipped";
    case PairResult::failed: return "failed";
  }
  return "?";
}

double BatchTotals::overlap() const {
  if (prepare_ms <= 0.0) return 0.0;
  const double hidden = prepare_ms + volume_ms + write_ms - 1000.0 * wall_s * workers;
  return std::clamp(hidden / prepare_ms, 0.0, 1.0);
}

RunLog::RunLog(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the batch log: " + std::strerror(errno));
}

RunLog::~RunLog() {
  if (fd_ >= 0) ::close(fd_);
}

void RunLog::append(const std::string& json_object) {
  const std::string line = json_object + "\n";
  const ssize_t n = ::write(fd_, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size()))
    throw std::runtime_error(path_ + ": cannot append to the batch log: " +
                             (n < 0 ? std::strerror(errno) : std::string("short write (disk full?)")));
}

BatchReporter::BatchReporter(RunLog& log, int pairs, bool terminal, std::string position_label, std::FILE* out,
                             std::FILE* errors)
    : log_(log), pairs_(pairs), terminal_(terminal), position_label_(std::move(position_label)), out_(out),
      errors_(errors) {}

void BatchReporter::start(const std::string& start_json) {
  const std::lock_guard lock(mutex_);
  start_ = std::chrono::steady_clock::now();
  log_.append(start_json);
  if (terminal_) draw_bar();
}

void BatchReporter::pair(const PairReport& r) {
  const std::lock_guard lock(mutex_);
  JsonObject json;
  json.add("event", "pair").add("line", r.line).add("name", r.name).add("result", pair_result_name(r.result));
  if (!r.reason.empty()) json.add("reason", r.reason);
  json.add("worker", r.worker).add("device", r.device).add("width", r.width).add("height", r.height);
  json.add("check_ms", r.check_ms).add("read_ms", r.read_ms).add("features_ms", r.features_ms);
  json.add("volume_ms", r.volume_ms).add("write_ms", r.write_ms).add("elapsed_s", seconds_since(start_));
  log_.append(json.str());

  switch (r.result) {
    case PairResult::done:
      ++totals_.done;
      totals_.pixels += r.pixels();
      totals_.prepare_ms += r.check_ms + r.read_ms + r.features_ms;
      totals_.volume_ms += r.volume_ms;
      totals_.write_ms += r.write_ms;
      break;
    case PairResult::skipped: ++totals_.skipped; break;
    case PairResult::failed: ++totals_.failed; break;
  }
  const int finished = totals_.done + totals_.skipped + totals_.failed;
  if (terminal_) std::fputs("\r\033[K", out_);
  if (r.result == PairResult::failed) {
    std::fflush(out_);
    std::fprintf(errors_, "batch: %s %d (%s): failed: %s\n", position_label_.c_str(), r.line, r.name.c_str(),
                 r.reason.c_str());
    std::fflush(errors_);
  }
  if (terminal_) {
    draw_bar();
  } else if (r.result == PairResult::done) {
    std::fprintf(out_, "batch %d/%d: %s done, %dx%d in %.0f ms (read %.0f, features %.0f, volume %.0f, write %.0f)\n",
                 finished, pairs_, r.name.c_str(), r.width, r.height,
                 r.check_ms + r.read_ms + r.features_ms + r.volume_ms + r.write_ms, r.read_ms, r.features_ms,
                 r.volume_ms, r.write_ms);
  } else if (r.result == PairResult::skipped) {
    std::fprintf(out_, "batch %d/%d: %s skipped: %s\n", finished, pairs_, r.name.c_str(), r.reason.c_str());
  }
  std::fflush(out_);
}

void BatchReporter::draw_bar() {
  const int finished = totals_.done + totals_.skipped + totals_.failed;
  constexpr int kWidth = 30;
  const int filled = pairs_ > 0 ? kWidth * finished / pairs_ : kWidth;
  const double elapsed = seconds_since(start_);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(out_, "[%s] %d/%d pairs", bar.c_str(), finished, pairs_);
  if (totals_.failed > 0) std::fprintf(out_, " (%d failed)", totals_.failed);
  if (totals_.done > 0 && elapsed > 0.0) {
    std::fprintf(out_, "  %.2f Mpx/s", static_cast<double>(totals_.pixels) / elapsed * 1e-6);
    const int processed = totals_.done + totals_.failed;  // skipped pairs cost next to nothing
    const double eta = elapsed / processed * (pairs_ - finished);
    std::fprintf(out_, "  ETA %s", duration_text(eta).c_str());
  }
  std::fflush(out_);
}

BatchTotals BatchReporter::finish(const std::string& end_json_members, int workers) {
  const std::lock_guard lock(mutex_);
  totals_.wall_s = seconds_since(start_);
  totals_.workers = workers;
  const double wall = std::max(totals_.wall_s, 1e-9);
  JsonObject json;
  json.add("event", "end").add("done", totals_.done).add("skipped", totals_.skipped).add("failed", totals_.failed);
  json.add("wall_s", totals_.wall_s).add("pairs_per_s", totals_.done / wall);
  json.add("pixels_per_s", static_cast<double>(totals_.pixels) / wall);
  json.add("prepare_ms", totals_.prepare_ms).add("volume_ms", totals_.volume_ms).add("write_ms", totals_.write_ms);
  json.add("overlap", totals_.overlap());
  std::string line = json.str();
  if (!end_json_members.empty()) line.insert(line.size() - 1, "," + end_json_members);
  log_.append(line);
  if (terminal_) std::fputs("\n", out_);
  std::fprintf(out_,
               "batch: %d done, %d skipped, %d failed in %.1f s: %.3f pairs/s, %.3f Mpx/s; overlap %.0f%% "
               "(preparation %.1f s, volume %.1f s, write %.1f s summed over pairs)\n",
               totals_.done, totals_.skipped, totals_.failed, totals_.wall_s, totals_.done / wall,
               static_cast<double>(totals_.pixels) / wall * 1e-6, 100.0 * totals_.overlap(), totals_.prepare_ms * 1e-3,
               totals_.volume_ms * 1e-3, totals_.write_ms * 1e-3);
  std::fflush(out_);
  return totals_;
}

}  // namespace matchboost::batch
