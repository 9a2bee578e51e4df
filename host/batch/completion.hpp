#pragma once
// The record that makes a batch pair finished, and how a rerun tells finished pairs from
// unfinished ones.
//
// After every output of a pair is in place, <pair folder>/done.json is written
// (atomically, last):
//   {"name":"Baby1","settings":{...},"files":[{"name":"cost.npy","bytes":N,"fnv1a64":"<16 hex>"},...]}
// `settings` is everything that shapes the outputs' bytes (images, model, mode, range,
// dtype, evaluation path). A pair is done when done.json holds exactly the record its
// current settings and the files now on disk give: every file present, of the recorded
// size and FNV-1a-64 (codebook::fnv1a64). Anything else (no record, a missing or changed
// file, other settings) means the pair is redone.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace matchboost::batch {

inline constexpr const char* kCompletionRecordName = "done.json";

struct FileChecksum {
  std::string name;
  std::uint64_t bytes = 0;
  std::uint64_t fnv1a64 = 0;
};

// The checksum of folder/name; std::runtime_error naming the file if it cannot be read.
FileChecksum checksum_file(const std::string& folder, const std::string& name);

// The record's text (one line, ending in '\n').
std::string completion_record(const std::string& pair_name, const std::string& settings_json,
                              std::span<const FileChecksum> files);

// Checksums `files` in `folder` and writes the record atomically; returns the checksums.
std::vector<FileChecksum> write_completion_record(const std::string& folder, const std::string& pair_name,
                                                  const std::string& settings_json,
                                                  const std::vector<std::string>& files);

// "" when the pair in `folder` is done for these settings and files, else why not
// ("no completion record", "cost.npy is missing", "its settings differ", "a file
// differs from its recorded checksum").
std::string why_not_done(const std::string& folder, const std::string& pair_name, const std::string& settings_json,
                         const std::vector<std::string>& files);

// Removes what an earlier attempt at the pair may have left in `folder`: its record,
// the given output files and their temporary files (io::AtomicFileWriter's
// ".<name>.tmp.*"); other files are left alone. A missing folder is fine.
void clear_pair_folder(const std::string& folder, const std::vector<std::string>& files);

}  // namespace matchboost::batch
