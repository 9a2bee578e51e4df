// matchboost: one executable, one subcommand per job (`matchboost --help` lists them).

#include "tools/cli.hpp"
#include "tools/commands.hpp"

#include <exception>
#include <iostream>
#include <span>
#include <string_view>

namespace {

struct Subcommand {
  std::string_view name;
  std::string_view summary;
  int (*run)(std::span<char* const>);
};

constexpr Subcommand kSubcommands[] = {
    {"bench", "measure each pipeline stage on the CPU reference and the Vulkan device", matchboost::tools::run_bench},
    {"codebooks", "train the four bag-of-words vocabularies by k-means on training images", matchboost::tools::run_codebooks},
    {"train", "learn the matching classifier by boosting on pairs with ground truth or pseudo-labels", matchboost::tools::run_train},
    {"pseudo-labels", "the pseudo ground truth of pairs without any (census + SGM, confident pixels), scored where truth exists",
     matchboost::tools::run_pseudo_labels},
    {"stereo", "cost volume, disparity and validity of a rectified stereo pair", matchboost::tools::run_stereo},
    {"flow", "cost volume and winner-take-all optical flow of two frames", matchboost::tools::run_flow},
    {"change", "per-pixel change probability between two aligned images", matchboost::tools::run_change},
    {"eval", "score a model (and OpenCV baselines) on a dataset folder with ground truth", matchboost::tools::run_eval},
    {"batch", "the outputs of stereo, flow or change for every pair of a manifest: resumable, sharded", matchboost::tools::run_batch},
    {"verify", "check every stage of the device against the CPU reference on one input", matchboost::tools::run_verify},
    {"random-model", "write a seeded random model over given vocabularies (tests, benchmarks)", matchboost::tools::run_random_model},
    {"devices", "list the Vulkan devices and the limits matchboost reads from them", matchboost::tools::run_devices},
};

void print_usage(std::ostream& out) {
  out << "usage: matchboost <command> [options]\n\n"
         "matchboost learns and evaluates the matching function of Ladicky, Haene and Pollefeys\n"
         "on Vulkan compute, with a CPU reference of every kernel.\n\ncommands:\n";
  for (const Subcommand& c : kSubcommands) out << "  " << c.name << std::string(14 - c.name.size(), ' ') << c.summary << '\n';
  out << "\n`matchboost <command> --help` lists a command's options and their defaults.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(std::cout);
    return 0;
  }
  for (const Subcommand& c : kSubcommands) {
    if (c.name != name) continue;
    try {
      return c.run(std::span<char* const>(argv + 2, static_cast<std::size_t>(argc - 2)));
    } catch (const matchboost::cli::UsageError& e) {
      std::cerr << "matchboost: " << e.what() << '\n';
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "matchboost " << name << ": error: " << e.what() << '\n';
      return 1;
    }
  }
  std::cerr << "matchboost: unknown command '" << name << "'\n\n";
  print_usage(std::cerr);
  return 2;
}
