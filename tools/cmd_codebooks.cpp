// `matchboost codebooks`: trains the four bag-of-words vocabularies (texton, dense SIFT,
// local ternary patterns, self-similarity) by k-means on descriptors sampled from
// training images, estimates each one's soft-assignment kernel width, and writes them
// to one codebook file.

#include "host/codebook/codebook.hpp"
#include "host/codebook/kmeans.hpp"
#include "host/codebook/sample_descriptors.hpp"
#include "host/representation_stack.hpp"
#include "kernels_ref/soft_assign.hpp"
#include "tools/cli.hpp"
#include "tools/commands.hpp"
#include "host/io/image_input.hpp"
#include "host/json_writer.hpp"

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

// The rows of several sample matrices, one above the other.
Eigen::MatrixXf stack_rows(const std::vector<Eigen::MatrixXf>& parts) {
  Eigen::Index rows = 0;
  for (const Eigen::MatrixXf& m : parts) rows += m.rows();
  Eigen::MatrixXf all(rows, parts.front().cols());
  Eigen::Index at = 0;
  for (const Eigen::MatrixXf& m : parts) {
    all.middleRows(at, m.rows()) = m;
    at += m.rows();
  }
  return all;
}

// Splits comma-separated arguments ("a,b" -> {"a", "b"}).
std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t end = std::min(list.find(',', begin), list.size());
    if (end > begin) items.push_back(list.substr(begin, end - begin));
    begin = end + 1;
  }
  return items;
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
  const std::vector<std::string> images = find_images(split_list(parser.get("images")), parser.get("match"));
  std::printf("codebooks: %zu training images, %d samples per image and descriptor\n", images.size(), per_image);

  // Descriptors of every image, sampled at once: whole descriptor images do not fit
  // in memory for a training set.
  const DescriptorParams params;
  const bool progress_on_terminal = isatty(fileno(stdout)) != 0;
  // Training samples, and separately drawn ones (another seed, so mostly other pixels)
  // for the kernel widths: the median distance to the nearest word is biased low on the
  // very samples k-means fitted.
  std::array<std::vector<Eigen::MatrixXf>, kBagsOfWords> samples, held_out;
  const auto held_out_per_image =
      static_cast<std::size_t>((bandwidth_samples + static_cast<int>(images.size()) - 1) / static_cast<int>(images.size()));
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat bgr = io::read_colour(images[i]);
    const features::DescriptorImage texton = features::texton_responses(bgr, params.texton);
    for (int bag = 0; bag < kBagsOfWords; ++bag) {
      const features::DescriptorImage d = bag_descriptor(static_cast<Representation>(bag), bgr, params, texton);
      const std::uint64_t seed = 2 * (kBagsOfWords * i + static_cast<std::size_t>(bag));
      samples[static_cast<std::size_t>(bag)].push_back(
          codebook::sample_descriptors(d, static_cast<std::size_t>(per_image), seed));
      held_out[static_cast<std::size_t>(bag)].push_back(codebook::sample_descriptors(d, held_out_per_image, seed + 1));
    }
    if (progress_on_terminal) {
      std::printf("\r  descriptors: %zu/%zu images (%.0f s)", i + 1, images.size(), seconds_since(start));
      std::fflush(stdout);
    }
  }
  std::printf("%s  descriptors of %zu images: %.1f s\n", progress_on_terminal ? "\n" : "", images.size(),
              seconds_since(start));
  const double descriptor_seconds = seconds_since(start);

  codebook::KMeansParams kmeans;
  kmeans.words = words;
  kmeans.max_iterations = parser.get_int("max-iterations");
  std::vector<codebook::Codebook> books;
  JsonObject report;
  report.add("images", static_cast<int>(images.size())).add("descriptor_s", descriptor_seconds);
  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    Eigen::MatrixXf all = stack_rows(samples[static_cast<std::size_t>(bag)]);
    Eigen::MatrixXf held = stack_rows(held_out[static_cast<std::size_t>(bag)]);
    // Texton responses mix Lab Gaussians (~100 units) with derivatives and LoGs (a few
    // units): cluster them per dimension in units of their standard deviation, so that
    // every response counts. SIFT, LTP and self-similarity are normalised already.
    std::vector<float> dim_scale;
    if (static_cast<Representation>(bag) == Representation::texton_words) {
      const Eigen::RowVectorXf mean = all.colwise().mean();
      const Eigen::RowVectorXf deviation =
          ((all.rowwise() - mean).array().square().colwise().sum() / static_cast<float>(all.rows())).sqrt();
      for (Eigen::Index d = 0; d < deviation.size(); ++d) {
        if (!(deviation[d] > 0.0f))
          throw std::runtime_error("texton response " + std::to_string(d) + " does not vary over the training samples");
        dim_scale.push_back(1.0f / deviation[d]);
      }
      const Eigen::Map<const Eigen::RowVectorXf> scale(dim_scale.data(), static_cast<Eigen::Index>(dim_scale.size()));
      all = all.array().rowwise() * scale.array();
      held = held.array().rowwise() * scale.array();
    }
    const auto bag_start = std::chrono::steady_clock::now();
    codebook::KMeansReport km;
    codebook::Codebook book = codebook::train_codebook(all, kmeans, kBagDescriptorNames[static_cast<std::size_t>(bag)], &km);
    book.dim_scale = std::move(dim_scale);
    // estimate_bandwidth takes descriptors as contiguous rows.
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows_major = held;
    book.sigma = estimate_bandwidth(std::span<const float>(rows_major.data(), static_cast<std::size_t>(rows_major.size())),
                                    book.dims, {book.words, book.dims, book.centres});
    const double bag_seconds = seconds_since(bag_start);
    std::printf("  %-8s %6lld samples x %3d dims -> %d words: %d iterations (%s), inertia %.4g, sigma %.4g, %.1f s\n",
                book.descriptor.c_str(), static_cast<long long>(all.rows()), book.dims, book.words, km.iterations,
                codebook::to_string(km.stopped), km.inertia, static_cast<double>(book.sigma), bag_seconds);
    JsonObject entry;
    entry.add("samples", static_cast<long long>(all.rows())).add("dims", book.dims).add("iterations", km.iterations);
    entry.add("stopped", codebook::to_string(km.stopped)).add("inertia", km.inertia);
    entry.add("sigma", static_cast<double>(book.sigma)).add("seconds", bag_seconds);
    report.add_raw(book.descriptor, entry.str());
    books.push_back(std::move(book));
  }
  codebook::save_codebooks(parser.get("out"), books);
  const double total = seconds_since(start);
  std::printf("codebooks: wrote %s in %.1f s\n", parser.get("out").c_str(), total);
  report.add("out", parser.get("out")).add("total_s", total);
  if (parser.is_set("json")) std::cout << report.str() << '\n';
  return 0;
}

}  // namespace matchboost::tools
