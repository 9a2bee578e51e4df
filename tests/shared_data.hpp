#pragma once
// Where the tests find the real datasets (../shared/data/README.md), when a machine has
// them: MATCHBOOST_SHARED_DIR, else ../shared/data beside the repository.

#include <cstdlib>
#include <filesystem>

namespace matchboost::testing {

inline std::filesystem::path shared_data_dir() {
  if (const char* dir = std::getenv("MATCHBOOST_SHARED_DIR"); dir != nullptr && *dir != '\0') return dir;
  const std::filesystem::path repo = std::filesystem::path(__FILE__).parent_path().parent_path();
  return repo.parent_path() / "shared" / "data";
}

}  // namespace matchboost::testing
