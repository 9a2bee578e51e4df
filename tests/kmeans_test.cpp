#include "host/codebook/kmeans.hpp"
#include "host/codebook/sample_descriptors.hpp"
#include "util/splitmix64.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::codebook {
namespace {

// ---- synthetic data ----

class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  float operator()() {  // standard normal, Box-Muller
    const double u = 1.0 - rng_.unit(), v = rng_.unit();
    return static_cast<float>(std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v));
  }

 private:
  SplitMix64 rng_;
};

struct LabelledSamples {
  Eigen::MatrixXf samples;      // N x D
  std::vector<int> label;       // true cluster of each sample
  Eigen::MatrixXf centres;      // true centres, K x D
  Eigen::MatrixXf sample_mean;  // mean of each true cluster's samples, K x D
};

// `per_cluster` samples around each row of `centres`, isotropic with std dev `sigma`,
// interleaved (sample i belongs to cluster i % K) so no cluster sits in one block.
LabelledSamples gaussian_clusters(const Eigen::MatrixXf& centres, int per_cluster, float sigma, std::uint64_t seed) {
  const auto k = centres.rows(), d = centres.cols();
  LabelledSamples s;
  s.centres = centres;
  s.samples.resize(k * per_cluster, d);
  s.sample_mean = Eigen::MatrixXf::Zero(k, d);
  Gaussian noise(seed);
  for (Eigen::Index i = 0; i < s.samples.rows(); ++i) {
    const Eigen::Index c = i % k;
    for (Eigen::Index j = 0; j < d; ++j) s.samples(i, j) = centres(c, j) + sigma * noise();
    s.label.push_back(static_cast<int>(c));
    s.sample_mean.row(c) += s.samples.row(i) / static_cast<float>(per_cluster);
  }
  return s;
}

// Eight centres in 5-D, at 200 * the codewords of a [5,3] binary code (b0, b1, b2,
// b0^b1, b1^b2): any two differ in at least 2 coordinates, so they are >= 283 apart.
Eigen::MatrixXf separated_centres() {
  Eigen::MatrixXf c(8, 5);
  for (int k = 0; k < 8; ++k) {
    const int b0 = k & 1, b1 = (k >> 1) & 1, b2 = (k >> 2) & 1;
    c.row(k) << static_cast<float>(b0), static_cast<float>(b1), static_cast<float>(b2), static_cast<float>(b0 ^ b1),
        static_cast<float>(b1 ^ b2);
  }
  return 200.0f * c;
}

Eigen::MatrixXf uniform_samples(Eigen::Index n, Eigen::Index d, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Eigen::MatrixXf x(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < d; ++j) x(i, j) = static_cast<float>(rng.unit());
  return x;
}

// ---- brute-force references ----

Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> centres_of(const Codebook& c) {
  return {c.centres.data(), c.words, c.dims};
}

int nearest_word(const Codebook& c, const Eigen::RowVectorXf& x) {
  Eigen::Index best = 0;
  (centres_of(c).rowwise() - x).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

double brute_force_inertia(const Codebook& c, const Eigen::MatrixXf& samples) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i)
    sum += (centres_of(c).rowwise() - samples.row(i)).rowwise().squaredNorm().minCoeff();
  return sum;
}

// Every found word is the centre of exactly one true cluster, within `bound` of it, and
// every sample's nearest word is its own cluster's.
void expect_recovers(const Codebook& found, const LabelledSamples& truth, double bound) {
  ASSERT_EQ(found.words, truth.centres.rows());
  ASSERT_EQ(found.dims, truth.centres.cols());
  std::vector<int> cluster_of_word(static_cast<std::size_t>(found.words));
  std::set<int> clusters_found;
  for (int w = 0; w < found.words; ++w) {
    const Eigen::RowVectorXf centre = centres_of(found).row(w);
    Eigen::Index c = 0;
    const float distance = std::sqrt((truth.centres.rowwise() - centre).rowwise().squaredNorm().minCoeff(&c));
    cluster_of_word[static_cast<std::size_t>(w)] = static_cast<int>(c);
    clusters_found.insert(static_cast<int>(c));
    EXPECT_LT(distance, bound) << "word " << w << " vs true centre " << c;
    // With every sample assigned right, the word is its cluster's sample mean; the slack
    // is float rounding of means of values up to 200.
    EXPECT_LT((truth.sample_mean.row(c) - centre).norm(), 1e-3f) << "word " << w;
  }
  ASSERT_EQ(clusters_found.size(), static_cast<std::size_t>(found.words)) << "two words in one cluster";
  int wrong = 0;
  for (Eigen::Index i = 0; i < truth.samples.rows(); ++i)
    wrong += cluster_of_word[static_cast<std::size_t>(nearest_word(found, truth.samples.row(i)))] !=
             truth.label[static_cast<std::size_t>(i)];
  EXPECT_EQ(wrong, 0);
}

// ---- k-means ----

constexpr int kPerCluster = 500;
constexpr float kSigma = 1.0f;
// A found centre is the mean of its cluster's n samples, off the true centre by
// N(0, sigma^2/n) per coordinate: its squared distance is sigma^2/n * chi2(5), and
// P(chi2(5) > 30) < 2e-5, so it lies within sigma * sqrt(30 / n) = 0.245.
const double kCentreBound = kSigma * std::sqrt(30.0 / kPerCluster);

TEST(KMeans, RecoversWellSeparatedGaussianClusters) {
  const LabelledSamples truth = gaussian_clusters(separated_centres(), kPerCluster, kSigma, 11);
  KMeansParams params;
  params.words = 8;
  KMeansReport report;
  const Codebook found = train_codebook(truth.samples, params, "synthetic", &report);
  EXPECT_EQ(found.descriptor, "synthetic");
  expect_recovers(found, truth, kCentreBound);
  EXPECT_NEAR(report.inertia, brute_force_inertia(found, truth.samples), 1e-5 * report.inertia);
  // The expected inertia is about N * D * sigma^2 (= 20000).
  EXPECT_NEAR(report.inertia, 8.0 * kPerCluster * 5 * kSigma * kSigma, 0.05 * report.inertia);
}

TEST(KMeans, DifferentSeedsAlsoRecoverTheClusters) {
  const LabelledSamples truth = gaussian_clusters(separated_centres(), kPerCluster, kSigma, 12);
  KMeansParams params;
  params.words = 8;
  const Codebook reference = train_codebook(truth.samples, params, "synthetic");
  bool some_order_differs = false;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    params.seed = seed;
    const Codebook found = train_codebook(truth.samples, params, "synthetic");
    expect_recovers(found, truth, kCentreBound);
    some_order_differs |= nearest_word(found, truth.samples.row(0)) != nearest_word(reference, truth.samples.row(0)) ||
                          nearest_word(found, truth.samples.row(1)) != nearest_word(reference, truth.samples.row(1));
  }
  EXPECT_TRUE(some_order_differs) << "the seed seems unused: every seed numbered the words alike";
}

// Overlapping clusters over several blocks of samples: the hard case for determinism
// (many iterations, assignments that change late).
LabelledSamples overlapping_clusters() {
  Gaussian g(99);
  Eigen::MatrixXf centres(40, 16);
  for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = 2.0f * g();
  return gaussian_clusters(centres, 500, 1.0f, 100);  // 20000 samples: five blocks
}

TEST(KMeans, SameSeedGivesBitIdenticalCodebooks) {
  const LabelledSamples data = overlapping_clusters();
  KMeansParams params;
  params.words = 64;
  KMeansReport first_report, second_report;
  const Codebook first = train_codebook(data.samples, params, "x", &first_report);
  const Codebook second = train_codebook(data.samples, params, "x", &second_report);
  EXPECT_EQ(first.centres, second.centres);  // exact float equality
  EXPECT_EQ(first_report.iterations, second_report.iterations);
  EXPECT_EQ(first_report.inertia, second_report.inertia);
  EXPECT_GT(first_report.iterations, 3);
}

TEST(KMeans, ResultDoesNotDependOnTheThreadCount) {
  const LabelledSamples data = overlapping_clusters();
  KMeansParams params;
  params.words = 64;
  params.parallel = true;
  KMeansReport threaded_report, serial_report;
  const Codebook threaded = train_codebook(data.samples, params, "x", &threaded_report);
  params.parallel = false;
  const Codebook serial = train_codebook(data.samples, params, "x", &serial_report);
  EXPECT_EQ(threaded.centres, serial.centres);
  EXPECT_EQ(threaded_report.iterations, serial_report.iterations);
  EXPECT_EQ(threaded_report.inertia, serial_report.inertia);
}

TEST(KMeans, MoreWordsThanSamplesIsAnError) {
  const Eigen::MatrixXf samples = uniform_samples(10, 3, 1);
  KMeansParams params;
  params.words = 11;
  try {
    train_codebook(samples, params, "texton");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "train_codebook(texton): 11 words need at least as many samples, got 10");
  }
}

TEST(KMeans, FewerDistinctSamplesThanWordsIsAnError) {
  Eigen::MatrixXf samples(12, 2);
  for (int i = 0; i < 12; ++i) samples.row(i) << static_cast<float>(i % 3), 1.0f;  // three distinct values
  KMeansParams params;
  params.words = 4;
  EXPECT_THROW(
      try { train_codebook(samples, params, "ltp"); } catch (const std::invalid_argument& e) {
        EXPECT_STREQ(e.what(), "train_codebook(ltp): the samples have only 3 distinct values, fewer than 4 words");
        throw;
      },
      std::invalid_argument);
}

TEST(KMeans, NonFiniteSamplesAndBadParametersAreErrors) {
  Eigen::MatrixXf samples = uniform_samples(20, 3, 2);
  KMeansParams params;
  params.words = 4;
  params.max_iterations = 0;
  EXPECT_THROW(train_codebook(samples, params, "x"), std::invalid_argument);
  params.max_iterations = 10;
  params.tolerance = -1.0;
  EXPECT_THROW(train_codebook(samples, params, "x"), std::invalid_argument);
  params.tolerance = 1e-4;
  params.words = 0;
  EXPECT_THROW(train_codebook(samples, params, "x"), std::invalid_argument);
  params.words = 4;
  samples(3, 1) = std::nanf("");
  EXPECT_THROW(train_codebook(samples, params, "x"), std::invalid_argument);
}

TEST(KMeans, AsManyWordsAsSamplesPutsAWordOnEverySample) {
  const Eigen::MatrixXf samples = uniform_samples(50, 4, 3);
  KMeansParams params;
  params.words = 50;
  KMeansReport report;
  const Codebook found = train_codebook(samples, params, "x", &report);
  EXPECT_LT(report.inertia, 1e-10);
  for (Eigen::Index i = 0; i < samples.rows(); ++i)
    EXPECT_LT((centres_of(found).rowwise() - samples.row(i)).rowwise().squaredNorm().minCoeff(), 1e-12f);
}

TEST(KMeans, ReportsStopWhenNoAssignmentChanges) {
  const LabelledSamples truth = gaussian_clusters(separated_centres(), kPerCluster, kSigma, 13);
  KMeansParams params;
  params.words = 8;
  params.tolerance = 0.0;  // only a fixed point (or the cap) stops it
  KMeansReport report;
  train_codebook(truth.samples, params, "x", &report);
  EXPECT_EQ(report.stopped, KMeansStop::assignments_unchanged) << to_string(report.stopped);
  EXPECT_GE(report.iterations, 2);
  EXPECT_LT(report.iterations, params.max_iterations);
}

TEST(KMeans, ReportsStopAtMaxIterations) {
  const Eigen::MatrixXf samples = uniform_samples(5000, 8, 4);
  KMeansParams params;
  params.words = 64;
  params.max_iterations = 3;
  params.tolerance = 0.0;
  KMeansReport report;
  const Codebook found = train_codebook(samples, params, "x", &report);
  EXPECT_EQ(report.stopped, KMeansStop::max_iterations) << to_string(report.stopped);
  EXPECT_EQ(report.iterations, 3);
  // The report describes the returned centres, not the ones an extra update would give.
  EXPECT_NEAR(report.inertia, brute_force_inertia(found, samples), 1e-5 * report.inertia);
}

TEST(KMeans, ReportsStopWhenInertiaDecreaseFallsBelowTolerance) {
  const Eigen::MatrixXf samples = uniform_samples(5000, 8, 5);
  KMeansParams params;
  params.words = 64;
  params.tolerance = 0.5;  // the first update already gains less than half
  KMeansReport report;
  train_codebook(samples, params, "x", &report);
  EXPECT_EQ(report.stopped, KMeansStop::inertia_converged) << to_string(report.stopped);
  EXPECT_EQ(report.iterations, 2);

  params.tolerance = 1e-3;
  KMeansReport longer;
  const Codebook found = train_codebook(samples, params, "x", &longer);
  EXPECT_EQ(longer.stopped, KMeansStop::inertia_converged) << to_string(longer.stopped);
  EXPECT_GT(longer.iterations, 2);
  EXPECT_LT(longer.inertia, report.inertia);
  EXPECT_NEAR(longer.inertia, brute_force_inertia(found, samples), 1e-5 * longer.inertia);
}

TEST(KMeans, EmptyWordIsReseededAtTheFarthestSample) {
  Eigen::MatrixXf samples(6, 1);
  samples << 0, 1, 2, 10, 11, 13;
  // The word at 1000 gets no sample. The farthest sample from its centre is 13 (4 from
  // 11), so the word moves there, and {0,1,2}, {10,11}, {13} is a fixed point.
  const Codebook initial{"x", 3, 1, {1.0f, 11.0f, 1000.0f}, 1.0f, {}};
  KMeansReport report;
  const Codebook found = refine_codebook(samples, initial, KMeansParams{}, &report);
  ASSERT_EQ(found.words, 3);
  EXPECT_NEAR(found.centres[0], 1.0f, 1e-5f);
  EXPECT_NEAR(found.centres[1], 10.5f, 1e-5f);
  EXPECT_NEAR(found.centres[2], 13.0f, 1e-5f);
  EXPECT_EQ(report.empty_clusters_reseeded, 1);
  EXPECT_EQ(report.stopped, KMeansStop::assignments_unchanged);
  EXPECT_EQ(report.iterations, 2);
  EXPECT_NEAR(report.inertia, 2.5, 1e-5);
}

TEST(KMeans, DuplicateInitialWordsAreSplit) {
  Eigen::MatrixXf samples(4, 1);
  samples << 0, 1, 5, 6;
  const Codebook initial{"x", 2, 1, {3.0f, 3.0f}, 1.0f, {}};  // the tie goes to word 0, word 1 starts empty
  KMeansReport report;
  const Codebook found = refine_codebook(samples, initial, KMeansParams{}, &report);
  EXPECT_EQ(report.empty_clusters_reseeded, 1);
  EXPECT_NEAR(std::min(found.centres[0], found.centres[1]), 0.5f, 1e-5f);
  EXPECT_NEAR(std::max(found.centres[0], found.centres[1]), 5.5f, 1e-5f);
}

// ---- the generator ----

TEST(KMeansRandom, SplitMix64MatchesTheReferenceSequence) {
  // The first outputs of the reference implementation for seed 0.
  SplitMix64 rng(0);
  EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(rng.next(), 0x06C45D188009454Full);
}

TEST(KMeansRandom, DrawsStayInRange) {
  SplitMix64 rng(7);
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.unit();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_LT(rng.below(7), 7u);
  }
  EXPECT_EQ(rng.below(1), 0u);
}

// ---- sampling descriptors ----

// Descriptor of pixel p is (p, p + 0.25, p + 0.5, ...): a row tells which pixel it came from.
features::DescriptorImage numbered_image(int width, int height, int dims, float first) {
  features::DescriptorImage image(width, height, dims);
  for (std::size_t p = 0; p < image.pixels(); ++p)
    for (int d = 0; d < dims; ++d)
      image.data[p * static_cast<std::size_t>(dims) + static_cast<std::size_t>(d)] =
          first + static_cast<float>(p) + 0.25f * static_cast<float>(d);
  return image;
}

std::vector<int> pixels_of(const Eigen::MatrixXf& rows, float first) {
  std::vector<int> p;
  for (Eigen::Index r = 0; r < rows.rows(); ++r) p.push_back(static_cast<int>(rows(r, 0) - first));
  return p;
}

TEST(KMeansSampleDescriptors, DrawsDistinctPixelsReproducibly) {
  const auto image = numbered_image(20, 15, 3, 0.0f);
  const Eigen::MatrixXf rows = sample_descriptors(image, 50, 42);
  ASSERT_EQ(rows.rows(), 50);
  ASSERT_EQ(rows.cols(), 3);
  const std::vector<int> pixels = pixels_of(rows, 0.0f);
  EXPECT_TRUE(std::is_sorted(pixels.begin(), pixels.end()));
  EXPECT_EQ(std::set<int>(pixels.begin(), pixels.end()).size(), 50u);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    const int p = pixels[static_cast<std::size_t>(r)];
    ASSERT_GE(p, 0);
    ASSERT_LT(p, 300);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(rows(r, d), image.descriptor(p % 20, p / 20)[static_cast<std::size_t>(d)]);
  }
  EXPECT_EQ(sample_descriptors(image, 50, 42), rows);
  EXPECT_NE(pixels_of(sample_descriptors(image, 50, 43), 0.0f), pixels);
}

TEST(KMeansSampleDescriptors, EveryPixelIsEquallyLikely) {
  // 10 of 100 pixels, 2000 times: each pixel is expected 200 times, std dev
  // sqrt(2000 * 0.1 * 0.9) = 13.4; 6 std devs either side.
  const auto image = numbered_image(10, 10, 1, 0.0f);
  std::vector<int> hits(100, 0);
  for (std::uint64_t seed = 0; seed < 2000; ++seed)
    for (const int p : pixels_of(sample_descriptors(image, 10, seed), 0.0f)) ++hits[static_cast<std::size_t>(p)];
  for (int p = 0; p < 100; ++p) EXPECT_NEAR(hits[static_cast<std::size_t>(p)], 200, 81) << "pixel " << p;
}

TEST(KMeansSampleDescriptors, TakesEveryPixelWhenTheCountCoversThem) {
  const auto image = numbered_image(7, 3, 2, 0.0f);
  const Eigen::MatrixXf rows = sample_descriptors(image, 1000, 1);
  ASSERT_EQ(rows.rows(), 21);
  for (Eigen::Index r = 0; r < 21; ++r) EXPECT_EQ(rows(r, 0), static_cast<float>(r));
}

TEST(KMeansSampleDescriptors, StacksImagesInOrder) {
  const std::vector<features::DescriptorImage> images = {numbered_image(10, 10, 2, 0.0f),
                                                         numbered_image(3, 2, 2, 1000.0f),
                                                         numbered_image(8, 8, 2, 2000.0f)};
  const Eigen::MatrixXf rows = sample_descriptors(images, 20, 5);
  ASSERT_EQ(rows.rows(), 20 + 6 + 20);
  for (Eigen::Index r = 0; r < 20; ++r) EXPECT_LT(rows(r, 0), 100.0f);
  for (Eigen::Index r = 20; r < 26; ++r) EXPECT_EQ(rows(r, 0), 1000.0f + static_cast<float>(r - 20));
  for (Eigen::Index r = 26; r < 46; ++r) EXPECT_GE(rows(r, 0), 2000.0f);
  EXPECT_EQ(sample_descriptors(images, 20, 5), rows);

  const std::vector<features::DescriptorImage> mixed = {numbered_image(4, 4, 2, 0.0f), numbered_image(4, 4, 3, 0.0f)};
  EXPECT_THROW(sample_descriptors(mixed, 5, 1), std::invalid_argument);
}

// ---- benchmark, run by hand ----
//   build-kmeans/tests/matchboost_tests --gtest_also_run_disabled_tests --gtest_filter='*KMeansBenchmark*'

void time_training(const char* what, const Eigen::MatrixXf& samples) {
  KMeansParams seeding_only;  // k-means++ plus one assignment step
  seeding_only.max_iterations = 1;
  auto start = std::chrono::steady_clock::now();
  train_codebook(samples, seeding_only, "bench");
  const double seeding_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  KMeansReport report;
  start = std::chrono::steady_clock::now();
  train_codebook(samples, KMeansParams{}, "bench", &report);
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s: %td x %td samples, 512 words: seeding + 1 assignment %.2f s, full %.2f s "
              "(%d iterations, %s, inertia %.6g, %d empty words re-seeded)\n",
              what, samples.rows(), samples.cols(), seeding_s, total_s, report.iterations, to_string(report.stopped),
              report.inertia, report.empty_clusters_reseeded);
}

TEST(DISABLED_KMeansBenchmark, Train512WordsOn100kSamplesOf128Dims) {
  time_training("uniform noise (no structure: worst case)", uniform_samples(100000, 128, 1));
  Gaussian g(2);
  Eigen::MatrixXf centres(2000, 128);
  for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = 3.0f * g();
  time_training("2000 overlapping Gaussian blobs", gaussian_clusters(centres, 50, 1.0f, 3).samples);
}

}  // namespace
}  // namespace matchboost::codebook
