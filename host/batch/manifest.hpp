#pragma once
// The list of pairs a batch run processes (`matchboost batch --manifest FILE`).
//
// One pair per line: the first image, the second image and, optionally, the name of the
// pair's output folder, separated by spaces or tabs. A field holding spaces is written in
// double quotes, with \" and \\ inside. A field starting with # (outside quotes) begins a
// comment that runs to the end of the line; blank and comment-only lines are skipped.
// Relative image paths are relative to the manifest's folder. Without a name, the pair
// is named after its first image's path as written, extension removed and every '/'
// turned into '_' ("Baby1/view1.png" -> "Baby1_view1").
//
//   # scene         left                right               name
//   Baby1/view1.png Baby1/view5.png     baby1
//   "with space/l.png" "with space/r.png"

#include <string>
#include <string_view>
#include <vector>

namespace matchboost::batch {

struct ManifestPair {
  int line = 0;            // 1-based line in the manifest
  std::string first_path;  // resolved against the manifest's folder
  std::string second_path;
  std::string name;        // output folder name, unique in the manifest
};

// Parses manifest text; `base_folder` resolves relative paths ("" leaves them as they
// are), `source_name` names the manifest in errors. Throws std::runtime_error
// "<source>:<line>: <reason>" for a line with too few or too many fields, an unterminated
// quote, a name that cannot be a folder name (empty, ".", "..", a '/', a control
// character) or one used twice (naming both lines), and for a manifest with no pair.
std::vector<ManifestPair> parse_manifest(std::string_view text, const std::string& base_folder,
                                         const std::string& source_name);

// Reads and parses the manifest file at `path` (relative paths against its folder).
std::vector<ManifestPair> read_manifest(const std::string& path);

}  // namespace matchboost::batch
