#include "host/model/training_record.hpp"

#include <charconv>
#include <cmath>
#include <string_view>

namespace matchboost::model {

namespace {

// The text right after `"key":` in flat JSON, empty where the key is absent.
std::string_view member_value(std::string_view json, std::string_view key) {
  std::string quoted(1, '"');
  quoted.append(key);
  quoted.append("\":");
  const std::size_t at = json.find(quoted);
  return at == std::string_view::npos ? std::string_view{} : json.substr(at + quoted.size());
}

// The string value at the start of `value` (unescaped text up to the closing quote;
// the trainer's values hold no escaped quotes where it matters here).
std::optional<std::string_view> string_at(std::string_view value) {
  if (value.empty() || value.front() != '"') return std::nullopt;
  const std::size_t end = value.find('"', 1);
  if (end == std::string_view::npos) return std::nullopt;
  return value.substr(1, end - 1);
}

template <typename Number>
std::optional<Number> number_at(std::string_view text) {
  Number n{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (error != std::errc{} || end == text.data()) return std::nullopt;
  return n;
}

}  // namespace

TrainingRecord training_record(const Model& model) {
  const std::string_view json = model.training_config;
  TrainingRecord record;
  if (const auto task = string_at(member_value(json, "task"))) record.task = datasets::task_named(*task);
  if (const auto range = number_at<int>(member_value(json, "flow_range")); range && *range >= 0) record.flow_range = range;
  if (const auto data = string_at(member_value(json, "data"))) {
    constexpr std::string_view kScale = " at scale ";
    if (const std::size_t at = data->rfind(kScale); at != std::string_view::npos)
      if (const auto scale = number_at<double>(data->substr(at + kScale.size())); scale && std::isfinite(*scale) && *scale > 0.0)
        record.scale = scale;
  }
  return record;
}

}  // namespace matchboost::model
