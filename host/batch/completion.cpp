#include "host/batch/completion.hpp"

#include "host/codebook/codebook.hpp"
#include "host/io/atomic_file.hpp"
#include "host/io/json_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace matchboost::batch {

namespace {

namespace fs = std::filesystem;

std::string hex64(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

void remove_file(const fs::path& path) {
  std::error_code error;
  fs::remove(path, error);
  if (error) throw std::runtime_error(path.string() + ": cannot remove: " + error.message());
}

}  // namespace

FileChecksum checksum_file(const std::string& folder, const std::string& name) {
  const std::string bytes = io::read_file((fs::path(folder) / name).string());
  return {name, bytes.size(),
          codebook::fnv1a64(std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()))};
}

std::string completion_record(const std::string& pair_name, const std::string& settings_json,
                              std::span<const FileChecksum> files) {
  std::string list = "[";
  for (const FileChecksum& f : files) {
    if (list.size() > 1) list += ',';
    list += JsonObject()
                .add("name", f.name)
                .add("bytes", static_cast<long long>(f.bytes))
                .add("fnv1a64", hex64(f.fnv1a64))
                .str();
  }
  list += "]";
  return JsonObject().add("name", pair_name).add_raw("settings", settings_json).add_raw("files", list).str() + "\n";
}

std::vector<FileChecksum> write_completion_record(const std::string& folder, const std::string& pair_name,
                                                  const std::string& settings_json,
                                                  const std::vector<std::string>& files) {
  std::vector<FileChecksum> sums;
  for (const std::string& name : files) sums.push_back(checksum_file(folder, name));
  const std::string record = completion_record(pair_name, settings_json, sums);
  io::write_file_atomically((fs::path(folder) / kCompletionRecordName).string(),
                            std::span(reinterpret_cast<const unsigned char*>(record.data()), record.size()));
  return sums;
}

std::string why_not_done(const std::string& folder, const std::string& pair_name, const std::string& settings_json,
                         const std::vector<std::string>& files) {
  const fs::path record_path = fs::path(folder) / kCompletionRecordName;
  std::error_code error;
  if (!fs::is_regular_file(record_path, error)) return "no completion record";
  const std::string stored = io::read_file(record_path.string());
  std::vector<FileChecksum> sums;
  for (const std::string& name : files) {
    if (!fs::is_regular_file(fs::path(folder) / name, error)) return name + " is missing";
    sums.push_back(checksum_file(folder, name));
  }
  if (stored == completion_record(pair_name, settings_json, sums)) return "";
  if (stored.find(JsonObject::quote("settings") + ":" + settings_json) == std::string::npos) return "its settings differ";
  return "a file differs from its recorded checksum";
}

void clear_pair_folder(const std::string& folder, const std::vector<std::string>& files) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) return;
  remove_file(fs::path(folder) / kCompletionRecordName);  // first: the pair stops counting as done
  for (const std::string& name : files) remove_file(fs::path(folder) / name);
  std::vector<std::string> prefixes{io::temporary_file_prefix(kCompletionRecordName)};
  for (const std::string& name : files) prefixes.push_back(io::temporary_file_prefix(name));
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    for (const std::string& prefix : prefixes)
      if (name.rfind(prefix, 0) == 0) {
        remove_file(entry.path());
        break;
      }
  }
}

}  // namespace matchboost::batch
