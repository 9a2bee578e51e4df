// `matchboost codebooks`: trains the four bag-of-words vocabularies (texton, dense SIFT,
// local ternary patterns, self-similarity) by k-means on descriptors sampled from
// training images, estimates each one's soft-assignment kernel width, and writes them
// to one codebook file.

#include "host/codebook/codebook.hpp"
#include "host/codebook/vocabularies.hpp"
#include "host/io/image_file.hpp"
#include "host/io/json_writer.hpp"
#include "kernels_ref/soft_assign.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fnmatch.h>
#include <iostream>
#include <unistd.h>

namespace matchboost::tools {

namespace {

namespace fs = std::filesystem;

// Image files under `roots` (files as given, folders searched recursively for names
// matching the glob `pattern`), sorted so that a run is reproducible.
std::vector<std::string> find_images(const std::vector<std::string>& roots, const std::string& pattern) {
  std::vector<std::string> images;
  for (const std::string& root : roots) {
    if (root.empty()) continue;
    if (fs::is_regular_file(root)) {
      images.push_back(root);
    } else if (fs::is_directory(root)) {
      for (const auto& entry : fs::recursive_directory_iterator(root))
        if (entry.is_regular_file() && fnmatch(pattern.c_str(), entry.path().filename().c_str(), 0) == 0)
          images.push_back(entry.path().string());
    } else {
      throw std::runtime_error(root + ": no such file or folder");
    }
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) throw std::runtime_error("no training images matching '" + pattern + "' found");
  return images;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int run_codebooks(std::span<char* const> args) {
  cli::ArgParser parser("codebooks",
                        "Train the four bag-of-words vocabularies by k-means (k-means++ seeding, fixed seed) on\n"
                        "descriptors sampled from training images, and write them, with each vocabulary's\n"
                        "soft-assignment kernel width, to one codebook file.");
  parser.option("images", "PATHS", "../shared/data/stereo/train/middlebury2006_third",
                "comma-separated image files or folders searched recursively");
  parser.option("match", "GLOB", "view[15].png", "file-name pattern for images found in folders");
  parser.option("out", "FILE", "codebooks.mbcb", "codebook file to write (atomically)");
  parser.option("words", "N", "512", "visual words per descriptor (the paper: 512)");
  parser.option("samples-per-image", "N", "3000", "descriptors sampled per image and descriptor type");
  parser.option("bandwidth-samples", "N", "20000",
                "held-out samples (all images) for each kernel width: median nearest-word distance");
  parser.option("max-iterations", "N", "100", "k-means iteration cap (it normally stops on the inertia tolerance)");
  parser.flag("json", "print a JSON line with the training report");
  if (!parser.parse(args, std::cout)) return 0;

  const int words = parser.get_int("words"), per_image = parser.get_int("samples-per-image");
  const int bandwidth_samples = parser.get_int("bandwidth-samples");
  if (words < kNearestWords || per_image < 1 || bandwidth_samples < 1 || parser.get_int("max-iterations") < 1)
    throw cli::UsageError("codebooks: --words must be at least 8 and the counts positive");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string> images = find_images(cli::split_commas(parser.get("images")), parser.get("match"));
  std::printf("codebooks: %zu training images, %d samples per image and descriptor\n", images.size(), per_image);

  codebook::VocabularyParams params;
  params.words = words;
  params.samples_per_image = per_image;
  params.bandwidth_samples = bandwidth_samples;
  params.max_iterations = parser.get_int("max-iterations");
  const bool progress_on_terminal = isatty(fileno(stdout)) != 0;
  std::vector<codebook::VocabularyReport> reports;
  const std::vector<codebook::Codebook> books = codebook::train_vocabularies(
      images.size(), [&](std::size_t i) { return io::read_colour(images[i]); }, params,
      [&](std::size_t done, std::size_t total) {
        if (progress_on_terminal) {
          std::printf("\r  descriptors: %zu/%zu images (%.0f s)", done, total, seconds_since(start));
          std::fflush(stdout);
        }
      },
      &reports);
  if (progress_on_terminal) std::printf("\n");
  JsonObject report;
  report.add("images", static_cast<int>(images.size()));
  for (const codebook::VocabularyReport& r : reports) {
    std::printf("  %-8s %6lld samples x %3d dims -> %d words: %d iterations (%s), inertia %.4g, sigma %.4g, %.1f s\n",
                r.descriptor.c_str(), r.samples, r.dims, words, r.iterations, codebook::to_string(r.stopped), r.inertia,
                r.sigma, r.seconds);
    JsonObject entry;
    entry.add("samples", r.samples).add("dims", r.dims).add("iterations", r.iterations);
    entry.add("stopped", codebook::to_string(r.stopped)).add("inertia", r.inertia);
    entry.add("sigma", r.sigma).add("seconds", r.seconds);
    report.add_raw(r.descriptor, entry.str());
  }
  codebook::save_codebooks(parser.get("out"), books);
  const double total = seconds_since(start);
  std::printf("codebooks: wrote %s in %.1f s\n", parser.get("out").c_str(), total);
  report.add("out", parser.get("out")).add("total_s", total);
  if (parser.is_set("json")) std::cout << report.str() << '\n';
  return 0;
}

}  // namespace matchboost::tools
