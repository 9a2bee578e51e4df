#include "host/batch/shard.hpp"

#include <charconv>
#include <stdexcept>

namespace matchboost::batch {

namespace {

std::optional<long long> integer(const std::string& text) {
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

long long environment_integer(const Environment& environment, const char* name) {
  const char* value = environment(name);
  if (!value) throw std::invalid_argument(std::string(name) + " is not set");
  const std::optional<long long> n = integer(value);
  if (!n) throw std::invalid_argument(std::string(name) + "='" + value + "' is not an integer");
  return *n;
}

Shard checked(long long index, long long count, const std::string& what, const std::string& source) {
  if (count < 1 || count > 1'000'000'000)
    throw std::invalid_argument(what + ": the number of shards must be between 1 and 10^9, got " + std::to_string(count));
  if (index < 0 || index >= count)
    throw std::invalid_argument(what + ": shard index " + std::to_string(index) + " is outside 0.." +
                                std::to_string(count - 1));
  return {static_cast<int>(index), static_cast<int>(count), source};
}

Shard slurm_shard(const Environment& environment) {
  const long long id = environment_integer(environment, "SLURM_ARRAY_TASK_ID");
  const long long count = environment_integer(environment, "SLURM_ARRAY_TASK_COUNT");
  const long long min = environment("SLURM_ARRAY_TASK_MIN") ? environment_integer(environment, "SLURM_ARRAY_TASK_MIN") : 0;
  const long long step =
      environment("SLURM_ARRAY_TASK_STEP") ? environment_integer(environment, "SLURM_ARRAY_TASK_STEP") : 1;
  const std::string what = "Slurm array task " + std::to_string(id) + " (min " + std::to_string(min) + ", step " +
                           std::to_string(step) + ", count " + std::to_string(count) + ")";
  if (step < 1) throw std::invalid_argument(what + ": SLURM_ARRAY_TASK_STEP must be positive");
  if (id < min || (id - min) % step != 0)
    throw std::invalid_argument(what + ": the index is not on its range's step; give --shard K/N");
  return checked((id - min) / step, count, what + " is not one evenly spaced range; give --shard K/N", "slurm");
}

}  // namespace

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const std::optional<long long> k = slash == std::string::npos ? std::nullopt : integer(text.substr(0, slash));
  const std::optional<long long> n = slash == std::string::npos ? std::nullopt : integer(text.substr(slash + 1));
  if (!k || !n) throw std::invalid_argument("--shard expects K/N (e.g. 0/4), got '" + text + "'");
  return checked(*k, *n, "--shard " + text, "--shard");
}

Shard resolve_shard(const std::string& option, std::optional<int> shard_count, const Environment& environment) {
  const char* kubernetes_index = environment("JOB_COMPLETION_INDEX");
  if (shard_count && !kubernetes_index)
    throw std::invalid_argument("--shard-count is the number of shards of a Kubernetes Indexed Job and needs "
                                "JOB_COMPLETION_INDEX; give --shard K/N otherwise");
  if (!option.empty()) return parse_shard(option);
  if (environment("SLURM_ARRAY_TASK_ID")) return slurm_shard(environment);
  if (kubernetes_index) {
    if (!shard_count)
      throw std::invalid_argument("JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but the number of shards is "
                                  "not: give --shard-count N, the Job's spec.completions");
    return checked(environment_integer(environment, "JOB_COMPLETION_INDEX"), *shard_count,
                   "Kubernetes JOB_COMPLETION_INDEX", "kubernetes");
  }
  return {};
}

}  // namespace matchboost::batch
