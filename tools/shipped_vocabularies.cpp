#include "tools/shipped_vocabularies.hpp"

#include "host/codebook/codebook.hpp"
#include "tools/cli.hpp"

namespace matchboost::tools {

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
