#include "host/batch/manifest.hpp"

#include "host/io/atomic_file.hpp"

#include <filesystem>
#include <map>
#include <stdexcept>

namespace matchboost::batch {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& source, int line, const std::string& reason) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + reason);
}

// The fields of one line, comments dropped.
std::vector<std::string> split_fields(std::string_view line, const std::string& source, int number) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    if (line[i] == ' ' || line[i] == '\t' || line[i] == '\r') {
      ++i;
      continue;
    }
    if (line[i] == '#') break;
    std::string field;
    if (line[i] == '"') {
      for (++i;; ++i) {
        if (i >= line.size()) fail(source, number, "unterminated quote");
        if (line[i] == '"') break;
        if (line[i] == '\\' && i + 1 < line.size() && (line[i + 1] == '"' || line[i + 1] == '\\')) ++i;
        field += line[i];
      }
      ++i;
      if (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r')
        fail(source, number, "a closing quote must end its field");
    } else {
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') field += line[i++];
    }
    fields.push_back(std::move(field));
  }
  return fields;
}

std::string default_name(const std::string& first_as_written) {
  fs::path p(first_as_written);
  std::string name = p.replace_extension().lexically_normal().string();
  while (!name.empty() && name.front() == '/') name.erase(0, 1);
  for (char& c : name)
    if (c == '/') c = '_';
  return name;
}

// Why `name` cannot name a folder inside the output folder, or "".
std::string bad_name_reason(const std::string& name) {
  if (name.empty()) return "the pair's name is empty";
  if (name == "." || name == "..") return "the pair's name '" + name + "' is not a folder name";
  for (const char c : name) {
    if (c == '/') return "the pair's name '" + name + "' holds a '/'";
    if (static_cast<unsigned char>(c) < 0x20) return "the pair's name holds a control character";
  }
  return "";
}

}  // namespace

std::vector<ManifestPair> parse_manifest(std::string_view text, const std::string& base_folder,
                                         const std::string& source_name) {
  std::vector<ManifestPair> pairs;
  std::map<std::string, int> line_of_name;
  int number = 0;
  for (std::size_t begin = 0; begin <= text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    const std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    if (line.find('\0') != std::string_view::npos) fail(source_name, number, "a NUL byte (not a text file?)");
    const std::vector<std::string> fields = split_fields(line, source_name, number);
    if (fields.empty()) continue;
    if (fields.size() < 2)
      fail(source_name, number, "expected FIRST SECOND [NAME], found one field '" + fields[0] + "'");
    if (fields.size() > 3)
      fail(source_name, number, "expected FIRST SECOND [NAME], found " + std::to_string(fields.size()) +
                                    " fields (quote paths that hold spaces)");
    if (fields[0].empty() || fields[1].empty()) fail(source_name, number, "an image path is empty");
    ManifestPair pair;
    pair.line = number;
    const auto resolve = [&](const std::string& p) {
      return base_folder.empty() || fs::path(p).is_absolute() ? p : (fs::path(base_folder) / p).string();
    };
    pair.first_path = resolve(fields[0]);
    pair.second_path = resolve(fields[1]);
    pair.name = fields.size() == 3 ? fields[2] : default_name(fields[0]);
    if (const std::string reason = bad_name_reason(pair.name); !reason.empty()) fail(source_name, number, reason);
    if (const auto [at, fresh] = line_of_name.emplace(pair.name, number); !fresh)
      fail(source_name, number, "the name '" + pair.name + "' is already used on line " + std::to_string(at->second) +
                                    " (two pairs would share an output folder)");
    pairs.push_back(std::move(pair));
  }
  if (pairs.empty()) throw std::runtime_error(source_name + ": the manifest lists no pair");
  return pairs;
}

std::vector<ManifestPair> read_manifest(const std::string& path) {
  const std::string text = io::read_file(path);
  const fs::path folder = fs::path(path).parent_path();
  return parse_manifest(text, folder.string(), path);  // "" (the current folder): paths as written
}

}  // namespace matchboost::batch
