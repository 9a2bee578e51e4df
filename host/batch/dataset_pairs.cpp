#include "host/batch/dataset_pairs.hpp"

namespace matchboost::batch {

std::vector<ManifestPair> dataset_pairs(const std::string& root, datasets::Task task) {
  std::vector<ManifestPair> pairs;
  for (const datasets::PairEntry& entry : datasets::list_pairs(root, task, datasets::Truth::optional)) {
    ManifestPair pair;
    pair.line = static_cast<int>(pairs.size()) + 1;
    pair.first_path = entry.first_path;
    pair.second_path = entry.second_path;
    pair.name = entry.name;
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

}  // namespace matchboost::batch
