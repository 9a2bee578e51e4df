// `matchboost verify`: every stage of the pipeline on the CPU reference and on a Vulkan
// device, on the same input, one row per stage with its measured difference beside the
// tolerance. How a user checks a new GPU or driver against the reference.

#include "host/datasets/synthetic_image.hpp"
#include "host/io/image_file.hpp"
#include "host/io/json_writer.hpp"
#include "host/model/random_model.hpp"
#include "host/pipeline/verify.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "tools/shipped_assets.hpp"

#include <cstdio>
#include <iostream>
#include <string>

namespace matchboost::tools {

int run_verify(std::span<char* const> args) {
  cli::ArgParser parser("verify",
                        "Run every stage on the CPU reference and on the Vulkan device on the same input and print\n"
                        "one row per stage: the measured difference beside its tolerance (exact, but for soft\n"
                        "assignment's near-ties), pass or fail. Exit status 1 when a stage fails. Without LEFT\n"
                        "RIGHT, a textured stereo pair of --size is generated; without --model, a seeded random\n"
                        "model over the shipped vocabularies cut to --words words.");
  parser.optional_positional("LEFT", "first image (with RIGHT)");
  parser.optional_positional("RIGHT", "second image");
  cli::add_device_option(parser);
  parser.option("size", "WxH", "96x64", "size of the generated pair");
  parser.option("model", "FILE", "", "classifier model (default: random, see --stumps, --words)");
  parser.option("stumps", "M", "200", "stumps of the random model");
  parser.option("words", "N", "16", "words per vocabulary of the random model; 0 = all 512 (slow on lavapipe)");
  parser.option("disparities", "D", "8", "cost volume: stereo disparities 0 .. D-1");
  parser.flag("validation", "enable the Vulkan validation layer; any message fails verify");
  parser.flag("json", "print JSON Lines (one object per stage, then a summary) instead of the table");
  if (!parser.parse(args, std::cout)) return 0;
  const bool json = parser.is_set("json");
  if (parser.positional_count() == 1) throw cli::UsageError("verify: give both LEFT and RIGHT, or neither");
  const int disparities = parser.get_int("disparities");
  if (disparities < 1) throw cli::UsageError("verify: --disparities must be positive");

  // Before the input: the device stacks in it must go before the device does.
  vk::Context context({parser.get("device"), parser.is_set("validation")});
  cv::Mat first, second;
  std::string input_text;
  if (parser.positional_count() == 2) {
    first = io::read_colour(parser.positional_value(0));
    second = io::read_colour(parser.positional_value(1));
    if (first.size() != second.size())
      throw std::runtime_error(parser.positional_value(0) + " and " + parser.positional_value(1) + " differ in size");
    input_text = parser.positional_value(0) + " " + parser.positional_value(1);
  } else {
    int width = 0, height = 0;
    char end = 0;
    if (std::sscanf(parser.get("size").c_str(), "%dx%d%c", &width, &height, &end) != 2 || width < 8 || height < 8)
      throw cli::UsageError("verify: --size expects WxH of at least 8x8, got '" + parser.get("size") + "'");
    std::tie(first, second) = synthetic_stereo_pair(width, height, 3, 1);
    input_text = "generated textured pair (disparity 3)";
  }
  std::string model_text;
  model::Model model;
  if (!parser.get("model").empty()) {
    model = model::load_model(parser.get("model"));
    model_text = parser.get("model");
  } else {
    const StackConfig shipped = vocabularies_cut_to(shipped_codebook_file(), parser.get_int("words"), "verify");
    model::RandomModelParams params;
    params.stumps = parser.get_int("stumps");
    model = model::random_model({shipped.codebooks.begin(), shipped.codebooks.end()}, params);
    model_text = "random, " + std::to_string(params.stumps) + " stumps, " + std::to_string(shipped.codebooks[0].words) + " words";
  }
  if (!json)
    std::printf("verify: device %s\n  input %dx%d: %s\n  model %s\n\n", context.info().describe().c_str(), first.cols,
                first.rows, input_text.c_str(), model_text.c_str());
  const VerifyInput in = prepare_verify_input(first, second, std::move(model), disparities, context);

  if (!json) std::printf("%-24s %-40s %-10s %s\n", "stage", "measured", "tolerance", "result");
  int failures = 0;
  verify_stages(in, {}, [&](const StageVerdict& v) {
    failures += !v.pass;
    if (json)
      std::printf("%s\n", JsonObject().add("verify", v.key).add("stage", v.stage).add("measured", v.measured)
                               .add("tolerance", v.tolerance).add("pass", v.pass).str().c_str());
    else
      std::printf("%-24s %-40s %-10s %s\n", v.stage.c_str(), v.measured.c_str(), v.tolerance.c_str(), v.pass ? "pass" : "FAIL");
    std::fflush(stdout);
  });
  const auto messages = context.take_validation_messages();
  if (!messages.empty()) {
    if (!json) std::printf("\nverify: %zu Vulkan validation message(s); first: %s\n", messages.size(), messages.front().c_str());
    ++failures;
  }
  if (json) {
    JsonObject summary;
    summary.add("verify", "summary").add("device", context.info().describe()).add("width", first.cols)
        .add("height", first.rows).add("input", input_text).add("model", model_text).add("failures", failures)
        .add("validation_messages", static_cast<long long>(messages.size()));
    std::printf("%s\n", summary.str().c_str());
  } else {
    std::printf("\nverify: %s\n", failures == 0 ? "every stage matches the reference"
                                                : (std::to_string(failures) + " check(s) failed").c_str());
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace matchboost::tools
