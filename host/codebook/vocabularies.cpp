#include "host/codebook/vocabularies.hpp"

#include "host/codebook/sample_descriptors.hpp"
#include "kernels_ref/soft_assign.hpp"

#include <chrono>
#include <stdexcept>

namespace matchboost::codebook {

namespace {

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

}  // namespace

std::vector<Codebook> train_vocabularies(std::size_t images, const std::function<cv::Mat(std::size_t)>& image_at,
                                         const VocabularyParams& params,
                                         const std::function<void(std::size_t, std::size_t)>& on_image,
                                         std::vector<VocabularyReport>* reports) {
  if (images == 0) throw std::invalid_argument("vocabularies: no training images");
  if (params.words < static_cast<int>(kNearestWords) || params.samples_per_image < 1 || params.bandwidth_samples < 1 ||
      params.max_iterations < 1)
    throw std::invalid_argument("vocabularies: words must be at least 8 and the counts positive");
  // Training samples, and separately drawn ones (another seed, so mostly other pixels)
  // for the kernel widths: the median distance to the nearest word is biased low on the
  // very samples k-means fitted.
  std::array<std::vector<Eigen::MatrixXf>, kBagsOfWords> samples, held_out;
  const auto held_out_per_image = (static_cast<std::size_t>(params.bandwidth_samples) + images - 1) / images;
  for (std::size_t i = 0; i < images; ++i) {
    const cv::Mat bgr = image_at(i);
    const features::DescriptorImage texton = features::texton_responses(bgr, params.descriptors.texton);
    for (int bag = 0; bag < kBagsOfWords; ++bag) {
      const features::DescriptorImage d = bag_descriptor(static_cast<Representation>(bag), bgr, params.descriptors, texton);
      const std::uint64_t seed = 2 * (kBagsOfWords * i + static_cast<std::size_t>(bag));
      samples[static_cast<std::size_t>(bag)].push_back(
          sample_descriptors(d, static_cast<std::size_t>(params.samples_per_image), seed));
      held_out[static_cast<std::size_t>(bag)].push_back(sample_descriptors(d, held_out_per_image, seed + 1));
    }
    if (on_image) on_image(i + 1, images);
  }

  KMeansParams kmeans;
  kmeans.words = params.words;
  kmeans.max_iterations = params.max_iterations;
  std::vector<Codebook> books;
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
    KMeansReport km;
    Codebook book = train_codebook(all, kmeans, kBagDescriptorNames[static_cast<std::size_t>(bag)], &km);
    book.dim_scale = std::move(dim_scale);
    // estimate_bandwidth takes descriptors as contiguous rows.
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows_major = held;
    book.sigma = estimate_bandwidth(std::span<const float>(rows_major.data(), static_cast<std::size_t>(rows_major.size())),
                                    book.dims, {book.words, book.dims, book.centres});
    if (reports)
      reports->push_back({book.descriptor, static_cast<long long>(all.rows()), book.dims, km.iterations, km.stopped,
                          km.inertia, static_cast<double>(book.sigma), seconds_since(bag_start)});
    books.push_back(std::move(book));
  }
  return books;
}

}  // namespace matchboost::codebook
