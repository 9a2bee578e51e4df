#include "tools/shipped_assets.hpp"

#include "host/codebook/codebook.hpp"
#include "tools/cli.hpp"

#include <filesystem>
#include <optional>

namespace matchboost::tools {

namespace {

namespace fs = std::filesystem;

// `relative` under the bundle's share/matchboost/ when the program runs from a bundle and
// the file is there.
std::optional<fs::path> in_bundle(const fs::path& relative) {
  std::error_code error;
  const fs::path program = fs::read_symlink("/proc/self/exe", error);
  if (error) return std::nullopt;
  const fs::path beside = program.parent_path().parent_path() / "share" / "matchboost" / relative;
  if (!fs::is_regular_file(beside, error)) return std::nullopt;
  return beside;
}

}  // namespace

std::string shipped_asset(const std::string& name) {
  return in_bundle(name).value_or(fs::path(MATCHBOOST_ASSET_DIR) / name).string();
}

std::string demo_image(const std::string& name) {
  return in_bundle(fs::path("demo") / name).value_or(fs::path("/usr/share/doc/opencv-doc/examples/data") / name).string();
}

StackConfig vocabularies_cut_to(const std::string& path, int words, const std::string& command) {
  StackConfig config = stack_config_from(codebook::load_codebooks(path));
  if (words <= 0) return config;
  for (codebook::Codebook& c : config.codebooks) {
    if (words > c.words)
      throw cli::UsageError(command + ": --words " + std::to_string(words) + " but codebook '" + c.descriptor + "' has " +
                            std::to_string(c.words));
    c.words = words;
    c.centres.resize(static_cast<std::size_t>(words) * static_cast<std::size_t>(c.dims));
  }
  return config;
}

}  // namespace matchboost::tools
