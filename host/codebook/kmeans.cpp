#include "host/codebook/kmeans.hpp"

#include "util/parallel.hpp"
#include "util/splitmix64.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

namespace matchboost::codebook {
namespace {

using Eigen::Index;
using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Samples per block of distance computations. A block's scores are kBlockSamples x
// words floats (8 MiB for 512 words), so memory stays bounded whatever N is, and the
// GEMM is still large enough to run at full speed. The split into blocks does not
// depend on the thread count, which keeps the result independent of it.
constexpr Index kBlockSamples = 4096;

std::size_t at(Index i) { return static_cast<std::size_t>(i); }

// body(i) for i in [0, n), on the worker threads or on the calling thread.
template <typename Body>
void run_range(Index n, bool parallel, Body&& body) {
  if (parallel) {
    matchboost::parallel_for(0, n, body);
  } else {
    for (Index i = 0; i < n; ++i) body(i);
  }
}

// body(first, rows) for each block of samples.
template <typename Body>
void for_each_block(Index samples, bool parallel, Body&& body) {
  const Index blocks = (samples + kBlockSamples - 1) / kBlockSamples;
  run_range(blocks, parallel, [&](Index b) {
    const Index first = b * kBlockSamples;
    body(first, std::min(kBlockSamples, samples - first));
  });
}

// The samples minus their mean, row-major. Centring loses nothing (k-means is
// translation invariant) and keeps ||x||^2 - 2 x.c + ||c||^2 from cancelling badly on
// descriptors far from the origin (SIFT is non-negative); row-major makes each sample
// contiguous for the per-sample distance and sum loops.
struct CentredSamples {
  RowMatrix x;
  Eigen::RowVectorXf mean;
};

CentredSamples centre_samples(const Eigen::Ref<const Eigen::MatrixXf>& samples) {
  CentredSamples c;
  c.mean = (samples.cast<double>().colwise().sum() / static_cast<double>(samples.rows())).cast<float>();
  c.x = samples.rowwise() - c.mean;
  return c;
}

void check_samples(const Eigen::Ref<const Eigen::MatrixXf>& samples, int words, const std::string& what) {
  if (words < 1) throw std::invalid_argument(what + ": words must be at least 1, got " + std::to_string(words));
  if (samples.cols() < 1) throw std::invalid_argument(what + ": samples have no dimensions");
  if (words > samples.rows())
    throw std::invalid_argument(what + ": " + std::to_string(words) + " words need at least as many samples, got " +
                                std::to_string(samples.rows()));
  if (!samples.allFinite()) throw std::invalid_argument(what + ": samples contain NaN or infinity");
}

void check_params(const KMeansParams& params, const std::string& what) {
  if (params.max_iterations < 1)
    throw std::invalid_argument(what + ": max_iterations must be at least 1, got " + std::to_string(params.max_iterations));
  if (!(params.tolerance >= 0.0)) throw std::invalid_argument(what + ": tolerance must be >= 0");
}

// k-means++ seeding. nearest2[i] is sample i's squared distance to the nearest centre
// chosen so far, updated with one pass over the samples per new centre: O(N k D) in
// all, the same order as one Lloyd iteration, as vectorised per-sample Eigen
// expressions split into blocks over the threads.
RowMatrix seed_centres(const RowMatrix& x, int words, SplitMix64& rng, bool parallel, const std::string& what) {
  const Index n = x.rows();
  RowMatrix centres(words, x.cols());
  std::vector<float> nearest2(at(n));

  centres.row(0) = x.row(static_cast<Index>(rng.below(static_cast<std::uint64_t>(n))));
  for_each_block(n, parallel, [&](Index first, Index rows) {
    for (Index i = first; i < first + rows; ++i) nearest2[at(i)] = (x.row(i) - centres.row(0)).squaredNorm();
  });

  for (Index k = 1; k < words; ++k) {
    // Summed in sample order in double, in this loop and the next alike, so the running
    // sum below ends exactly at `total` and the draw is a fixed function of the seed.
    double total = 0.0;
    for (const float d : nearest2) total += d;
    if (total == 0.0)
      throw std::invalid_argument(what + ": the samples have only " + std::to_string(k) + " distinct values, fewer than " +
                                  std::to_string(words) + " words");
    const double target = rng.unit() * total;
    double running = 0.0;
    Index pick = -1, last_positive = -1;
    for (Index i = 0; i < n; ++i) {
      const float d = nearest2[at(i)];
      if (d <= 0.0f) continue;  // already a centre: probability 0
      last_positive = i;
      running += d;
      if (running > target) {
        pick = i;
        break;
      }
    }
    if (pick < 0) pick = last_positive;  // only if rounding put target at total
    centres.row(k) = x.row(pick);
    for_each_block(n, parallel, [&](Index first, Index rows) {
      for (Index i = first; i < first + rows; ++i)
        nearest2[at(i)] = std::min(nearest2[at(i)], (x.row(i) - centres.row(k)).squaredNorm());
    });
  }
  return centres;
}

// Nearest centre of every sample (ties: lowest index) and the squared distance to it.
// The argmin uses ||c||^2 - 2 x.c from one GEMM per block (||x||^2 is the same for
// every centre); the distance to the winner is then recomputed directly, so that the
// inertia and the empty-cluster re-seeding see accurate distances.
void assign_samples(const RowMatrix& x, const RowMatrix& centres, bool parallel, std::vector<int>& word,
                    std::vector<float>& distance2) {
  const Eigen::VectorXf centre_norm2 = centres.rowwise().squaredNorm();
  const Index words = centres.rows();
  for_each_block(x.rows(), parallel, [&](Index first, Index rows) {
    RowMatrix products(rows, words);
    products.noalias() = x.middleRows(first, rows) * centres.transpose();
    Eigen::RowVectorXf score(words);
    for (Index r = 0; r < rows; ++r) {
      // A vectorised min, then the first word that attains it: faster than one scalar
      // compare-and-branch loop, and min is exact, so the tie rule is unaffected.
      score.noalias() = centre_norm2.transpose() - 2.0f * products.row(r);
      const float best_score = score.minCoeff();
      Index best = 0;
      while (score[best] != best_score) ++best;
      const Index i = first + r;
      word[at(i)] = static_cast<int>(best);
      distance2[at(i)] = (x.row(i) - centres.row(best)).squaredNorm();
    }
  });
}

// Gives every empty word the farthest sample (largest distance2, ties: lowest index)
// among those whose word keeps another sample. One always exists: with e empty words,
// the N >= words samples fill words - e words, so those hold at least e samples beyond
// one each. Returns how many words were re-seeded.
int reseed_empty_words(std::vector<int>& word, std::vector<float>& distance2, std::vector<Index>& count) {
  if (std::find(count.begin(), count.end(), 0) == count.end()) return 0;
  std::vector<Index> order(word.size());
  std::iota(order.begin(), order.end(), Index{0});
  std::sort(order.begin(), order.end(), [&](Index a, Index b) {
    return distance2[at(a)] != distance2[at(b)] ? distance2[at(a)] > distance2[at(b)] : a < b;
  });
  int reseeded = 0;
  std::size_t next = 0;
  for (std::size_t w = 0; w < count.size(); ++w) {
    if (count[w] != 0) continue;
    while (count[at(word[at(order[next])])] < 2) ++next;
    const Index s = order[next++];
    --count[at(word[at(s)])];
    word[at(s)] = static_cast<int>(w);
    count[w] = 1;
    distance2[at(s)] = 0.0f;
    ++reseeded;
  }
  return reseeded;
}

// Moves every centre to the mean of its samples, summed in sample order in double.
void update_centres(const RowMatrix& x, const std::vector<int>& word, const std::vector<Index>& count, bool parallel,
                    RowMatrix& centres) {
  // Members of each word, in sample order (a stable counting sort).
  std::vector<Index> offset(count.size() + 1, 0);
  std::partial_sum(count.begin(), count.end(), offset.begin() + 1);
  std::vector<Index> members(word.size());
  std::vector<Index> fill(offset.begin(), offset.end() - 1);
  for (std::size_t i = 0; i < word.size(); ++i) members[at(fill[at(word[i])]++)] = static_cast<Index>(i);

  run_range(centres.rows(), parallel, [&](Index w) {
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(x.cols());
    for (Index m = offset[at(w)]; m < offset[at(w) + 1]; ++m) sum += x.row(members[at(m)]).cast<double>();
    centres.row(w) = (sum / static_cast<double>(count[at(w)])).cast<float>();
  });
}

Codebook lloyd(const CentredSamples& data, RowMatrix centres, const KMeansParams& params, std::string name,
               KMeansReport* report_out) {
  const Index n = data.x.rows();
  KMeansReport report;
  std::vector<int> word(at(n), -1), previous(at(n), -1);
  std::vector<float> distance2(at(n));
  std::vector<Index> count(at(centres.rows()));
  double previous_inertia = std::numeric_limits<double>::infinity();

  for (int iteration = 1;; ++iteration) {
    std::swap(word, previous);
    assign_samples(data.x, centres, params.parallel, word, distance2);
    double inertia = 0.0;
    for (const float d : distance2) inertia += d;
    const bool unchanged = word == previous;
    report.iterations = iteration;
    report.inertia = inertia;
    if (iteration > 1 && unchanged) {
      report.stopped = KMeansStop::assignments_unchanged;
      break;
    }
    if (iteration > 1 && previous_inertia - inertia <= params.tolerance * previous_inertia) {
      report.stopped = KMeansStop::inertia_converged;
      break;
    }
    if (iteration >= params.max_iterations) {
      report.stopped = KMeansStop::max_iterations;
      break;
    }
    std::fill(count.begin(), count.end(), Index{0});
    for (const int w : word) ++count[at(w)];
    report.empty_clusters_reseeded += reseed_empty_words(word, distance2, count);
    update_centres(data.x, word, count, params.parallel, centres);
    previous_inertia = inertia;
  }

  Codebook codebook;
  codebook.descriptor = std::move(name);
  codebook.words = static_cast<int>(centres.rows());
  codebook.dims = static_cast<int>(centres.cols());
  const RowMatrix uncentred = centres.rowwise() + data.mean;
  codebook.centres.assign(uncentred.data(), uncentred.data() + uncentred.size());
  if (report_out) *report_out = report;
  return codebook;
}

}  // namespace

const char* to_string(KMeansStop stop) {
  switch (stop) {
    case KMeansStop::assignments_unchanged: return "no assignment changed";
    case KMeansStop::inertia_converged: return "relative inertia decrease below tolerance";
    case KMeansStop::max_iterations: return "max_iterations reached";
  }
  return "?";
}

Codebook train_codebook(const Eigen::Ref<const Eigen::MatrixXf>& samples, const KMeansParams& params,
                        std::string descriptor_name, KMeansReport* report) {
  const std::string what = "train_codebook(" + descriptor_name + ")";
  check_samples(samples, params.words, what);
  check_params(params, what);
  const CentredSamples data = centre_samples(samples);
  SplitMix64 rng(params.seed);
  RowMatrix centres = seed_centres(data.x, params.words, rng, params.parallel, what);
  return lloyd(data, std::move(centres), params, std::move(descriptor_name), report);
}

Codebook refine_codebook(const Eigen::Ref<const Eigen::MatrixXf>& samples, Codebook initial, const KMeansParams& params,
                         KMeansReport* report) {
  const std::string what = "refine_codebook(" + initial.descriptor + ")";
  check_samples(samples, initial.words, what);
  check_params(params, what);
  if (initial.dims != samples.cols())
    throw std::invalid_argument(what + ": codebook has " + std::to_string(initial.dims) + " dims, samples have " +
                                std::to_string(samples.cols()));
  if (initial.centres.size() != static_cast<std::size_t>(initial.words) * static_cast<std::size_t>(initial.dims))
    throw std::invalid_argument(what + ": centres.size() is not words * dims");
  const CentredSamples data = centre_samples(samples);
  RowMatrix centres =
      Eigen::Map<const RowMatrix>(initial.centres.data(), initial.words, initial.dims).rowwise() - data.mean;
  return lloyd(data, std::move(centres), params, std::move(initial.descriptor), report);
}

}  // namespace matchboost::codebook
