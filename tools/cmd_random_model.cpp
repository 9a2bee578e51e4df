// `matchboost random-model`: a seeded random classifier over given vocabularies, for
// tests and benchmarks (a trained model comes from training; see docs/models.md).

#include "host/codebook/codebook.hpp"
#include "host/model/model.hpp"
#include "host/model/random_model.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "tools/shipped_assets.hpp"

#include <cstdio>
#include <iostream>

namespace matchboost::tools {

int run_random_model(std::span<char* const> args) {
  cli::ArgParser parser("random-model",
                        "Write a seeded random model (random rectangles, stumps, thresholds) over the given\n"
                        "vocabularies: the same seed gives the same file on every platform. For benchmarks\n"
                        "and tests; its costs carry no information.");
  parser.option("codebooks", "FILE", shipped_codebook_file(), "vocabularies to embed");
  parser.option("out", "FILE", "", "model file to write (required)");
  parser.option("stumps", "M", "5000", "weak learners (the paper: 5000)");
  parser.option("rectangles", "N", "200", "rectangles per representation (the paper: 200)");
  parser.option("seed", "S", "1", "random seed");
  if (!parser.parse(args, std::cout)) return 0;
  if (parser.get("out").empty()) throw cli::UsageError("random-model: --out FILE is required");
  model::RandomModelParams params;
  params.seed = static_cast<std::uint64_t>(parser.get_int("seed"));
  params.stumps = parser.get_int("stumps");
  params.rectangles_per_representation = parser.get_int("rectangles");
  const model::Model m = model::random_model(codebook::load_codebooks(parser.get("codebooks")), params);
  model::save_model(parser.get("out"), m);
  std::printf("random-model: %zu stumps, hash %s, written to %s\n", m.stumps.size(), model::model_hash(m).c_str(),
              parser.get("out").c_str());
  return 0;
}

}  // namespace matchboost::tools
