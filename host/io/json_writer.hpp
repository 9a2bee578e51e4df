#pragma once
// A minimal JSON object writer for one-line machine-readable output.

#include <string>
#include <string_view>

namespace matchboost {

class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::string_view value);
  JsonObject& add(std::string_view key, const char* value) { return add(key, std::string_view(value)); }
  JsonObject& add(std::string_view key, double value);  // 6 significant digits: for reports
  // 17 significant digits, so that the text tells apart any two different doubles: for
  // settings compared as text (a batch's completion records).
  JsonObject& add_exact(std::string_view key, double value);
  JsonObject& add(std::string_view key, long long value);
  JsonObject& add(std::string_view key, int value) { return add(key, static_cast<long long>(value)); }
  JsonObject& add(std::string_view key, bool value);
  JsonObject& add_raw(std::string_view key, std::string_view json);  // value already JSON
  std::string str() const { return "{" + body_ + "}"; }

  static std::string quote(std::string_view s);

 private:
  void key(std::string_view k);
  std::string body_;
};

}  // namespace matchboost
