// The cost volume: device stump evaluation against the reference, bit for bit, and the
// reference against hand-computable cases.

#include "host/stumps/cost_volume.hpp"
#include "host/stumps/stumps_device_stereo.hpp"
#include "host/stumps/stumps_fast.hpp"
#include "kernels_ref/stumps.hpp"
#include "stack_fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace matchboost {
namespace {

using testing::sampled_config;
using testing::textured_image;
using testing::vulkan;

// The second image: the first shifted left by `shift` pixels (so stereo disparity
// `shift` matches) with a little noise.
cv::Mat shifted(const cv::Mat& image, int shift, std::uint64_t seed) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -shift, 0, 1, 0);
  cv::warpAffine(image, out, m, image.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  cv::Mat noise(image.size(), CV_8UC3);
  cv::theRNG().state = seed;
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(6));
  return out + noise;
}

// Random stumps: rectangles up to 10 units either way and up to 12 wide, so many hang
// over the borders; thresholds around zero (within a census bit's 0.5 on the fine
// channels); a and b in about ±1; half of them absolute.
StumpsByRepresentation random_stumps(const RepresentationStack& stack, int per_representation, std::uint64_t seed) {
  testing::Random random(seed);
  StumpsByRepresentation stumps;
  for (int r = 0; r < kRepresentations; ++r) {
    const auto rep = static_cast<Representation>(r);
    for (int i = 0; i < per_representation; ++i) {
      StumpSpec s;
      s.rect.x0 = static_cast<int>(random.uniform(-10, 10));
      s.rect.y0 = static_cast<int>(random.uniform(-10, 10));
      s.rect.x1 = s.rect.x0 + static_cast<int>(random.uniform(1, 12));
      s.rect.y1 = s.rect.y0 + static_cast<int>(random.uniform(1, 12));
      s.channel = static_cast<std::uint32_t>(random.uniform(0, stack.shape(rep).channels - 1));
      const bool fine = rep == Representation::texton_mean && s.channel >= features::kTextonDims;
      const float unit = rep == Representation::texton_mean
                             ? static_cast<float>(stack.texton_scale()) * (fine ? 0.5f : 4.0f)
                             : static_cast<float>(kWeightOne) * 0.2f;
      s.threshold = unit * static_cast<float>(random.uniform(-100, 100)) / 100.0f;
      s.a = static_cast<std::int32_t>(random.uniform(-65536, 65536));
      s.b = static_cast<std::int32_t>(random.uniform(-65536, 65536));
      s.absolute = random.uniform(0, 1) == 1;
      if (s.absolute) s.threshold = std::fabs(s.threshold);
      stumps[static_cast<std::size_t>(r)].push_back(s);
    }
  }
  return stumps;
}

std::vector<CandidateOffset> stereo_candidates(int d_min, int d_max) {
  std::vector<CandidateOffset> c;
  for (int d = d_min; d <= d_max; ++d) c.push_back({-d, 0});
  return c;
}

std::vector<CandidateOffset> flow_candidates(int range, int stride) {
  std::vector<CandidateOffset> c;
  for (int fy = -range; fy <= range; fy += stride)
    for (int fx = -range; fx <= range; fx += stride) c.push_back({fx, fy});
  return c;
}

// The whole volume as one array.
std::vector<std::int32_t> volume(const RepresentationStack& a, const RepresentationStack& b,
                                 const StumpsByRepresentation& stumps, std::span<const CandidateOffset> candidates,
                                 int rows_per_band, CostVolumeStats* stats = nullptr,
                                 CpuEvaluation evaluation = CpuEvaluation::reference) {
  std::vector<std::int32_t> out(static_cast<std::size_t>(a.width()) * static_cast<std::size_t>(a.height()) *
                                candidates.size());
  const std::size_t per_row = static_cast<std::size_t>(a.width()) * candidates.size();
  int next_row = 0;
  compute_cost_volume(
      a, b, stumps, candidates,
      [&](int row_begin, int row_end, std::span<const std::int32_t> acc) {
        EXPECT_EQ(row_begin, next_row);
        next_row = row_end;
        std::copy(acc.begin(), acc.end(), out.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(row_begin) * per_row));
      },
      a.path() == StackPath::device ? &vulkan() : nullptr, rows_per_band, 0, stats, evaluation);
  EXPECT_EQ(next_row, a.height());
  return out;
}

struct Pair {
  cv::Mat left, right;
  StackConfig config;
};

Pair make_pair(int width, int height, int shift) {
  Pair p;
  p.left = textured_image(width, height, 21);
  p.right = shifted(p.left, shift, 22);
  p.config = sampled_config(p.left, 16);
  return p;
}

class CostVolumeEquivalence : public testing::VulkanTest {};

TEST_F(CostVolumeEquivalence, StereoFlowAndChangeBitForBit) {
  const Pair pair = make_pair(53, 37, 3);  // odd sizes; partial cells at the right and bottom
  const RepresentationStack cpu1(pair.left, pair.config, StackPath::cpu_reference);
  const RepresentationStack cpu2(pair.right, pair.config, StackPath::cpu_reference);
  const RepresentationStack gpu1(pair.left, pair.config, StackPath::device, &vulkan());
  const RepresentationStack gpu2(pair.right, pair.config, StackPath::device, &vulkan());
  // The device stacks' soft assignments may differ from the reference's at near-ties,
  // so each path is compared with the reference evaluated on the same stacks'
  // integral images: CPU stacks built from the device's planes.
  const StumpsByRepresentation stumps = random_stumps(cpu1, 24, 5);
  const std::vector<std::vector<CandidateOffset>> modes = {stereo_candidates(-2, 9), flow_candidates(4, 2), {{0, 0}}};
  for (const auto& candidates : modes) {
    SCOPED_TRACE(std::to_string(candidates.size()) + " candidates");
    CostVolumeStats stats;
    const std::vector<std::int32_t> device = volume(gpu1, gpu2, stumps, candidates, 5, &stats);
    EXPECT_GT(stats.bands, 1);  // several tiles
    // Reference on the device stacks' own integral images.
    const RepresentationStack ref1 = RepresentationStack::from_integrals(gpu1), ref2 = RepresentationStack::from_integrals(gpu2);
    const std::vector<std::int32_t> reference = volume(ref1, ref2, stumps, candidates, 7);
    ASSERT_EQ(device.size(), reference.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < device.size(); ++i) differing += device[i] != reference[i];
    EXPECT_EQ(differing, 0u);
  }
}

// Fine channels (raw Lab and 5 x 5 census bits after the texton responses): the device
// volume and the fast CPU one equal the reference's bit for bit in every mode, with many
// average-feature stumps on the fine channels.
TEST_F(CostVolumeEquivalence, FineChannelsBitForBit) {
  Pair pair = make_pair(53, 37, 3);
  pair.config.fine = {true, 5, 5};
  const RepresentationStack gpu1(pair.left, pair.config, StackPath::device, &vulkan());
  const RepresentationStack gpu2(pair.right, pair.config, StackPath::device, &vulkan());
  ASSERT_EQ(gpu1.shape(Representation::texton_mean).channels, 17 + 3 + 24);
  const RepresentationStack ref1 = RepresentationStack::from_integrals(gpu1), ref2 = RepresentationStack::from_integrals(gpu2);
  const StumpsByRepresentation stumps = random_stumps(ref1, 48, 13);
  const auto& means = stumps[static_cast<std::size_t>(Representation::texton_mean)];
  EXPECT_GT(std::count_if(means.begin(), means.end(), [](const StumpSpec& s) { return s.channel >= 17; }), 12);
  const std::vector<std::vector<CandidateOffset>> modes = {stereo_candidates(-2, 9), flow_candidates(4, 2), {{0, 0}}};
  for (const auto& candidates : modes) {
    SCOPED_TRACE(std::to_string(candidates.size()) + " candidates");
    const std::vector<std::int32_t> reference = volume(ref1, ref2, stumps, candidates, 7);
    EXPECT_EQ(volume(gpu1, gpu2, stumps, candidates, 5), reference);
    EXPECT_EQ(volume(ref1, ref2, stumps, candidates, 5, nullptr, CpuEvaluation::fast), reference);
  }
}

// The stereo kernels on the device (tables, uncropped tests, cropped tests): disparity
// ranges wider than one invocation's 16 and than the image (the border bands overlap),
// d_min < 0, odd sizes, every representation's rectangles over every border, bands of 6
// rows (most start inside a 4 x 4 cell: the bags of words run on their cells, then
// cell_spread.comp) and blocks of at most 16 stumps so that every pass runs many times,
// against the reference on the same integral images. The d_min of the ranges take every
// value modulo 4, so every shift of the tables' layout runs (stumps_stereo.comp reads them
// as vec4s).
TEST_F(CostVolumeEquivalence, StereoPassesWideRangesBitForBit) {
  const Pair pair = make_pair(53, 37, 3);
  const RepresentationStack gpu1(pair.left, pair.config, StackPath::device, &vulkan());
  const RepresentationStack gpu2(pair.right, pair.config, StackPath::device, &vulkan());
  const RepresentationStack ref1 = RepresentationStack::from_integrals(gpu1), ref2 = RepresentationStack::from_integrals(gpu2);
  const StumpsByRepresentation stumps = random_stumps(ref1, 40, 11);
  for (const auto& [d_min, d_max] : {std::pair{-7, 62}, std::pair{-60, -50}, std::pair{2, 21}, std::pair{3, 40}}) {
    SCOPED_TRACE("d " + std::to_string(d_min) + ".." + std::to_string(d_max));
    const std::vector<CandidateOffset> candidates = stereo_candidates(d_min, d_max);
    std::vector<std::int32_t> device(static_cast<std::size_t>(53 * 37) * candidates.size());
    CostVolumeStats stats;
    run_device_stereo(vulkan(), gpu1, gpu2, stumps, candidates,
                      [&](int row_begin, int, std::span<const std::int32_t> acc) {
                        std::copy(acc.begin(), acc.end(),
                                  device.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(row_begin) * 53u *
                                                                               candidates.size()));
                      },
                      6, 0, stats, 16);
    EXPECT_GT(stats.dispatches, 2 * 5 * 7);  // several blocks per representation in each of 7 bands
    EXPECT_EQ(device, volume(ref1, ref2, stumps, candidates, 0));
  }
}

// The fast CPU path: the same volume as the reference, bit for bit, in every mode and
// with bands of several sizes (its tables cover only the rows a band reads).
TEST(CostVolumeFastCpu, MatchesReferenceBitForBit) {
  const Pair pair = make_pair(53, 37, 3);
  const RepresentationStack a(pair.left, pair.config, StackPath::cpu_reference);
  const RepresentationStack b(pair.right, pair.config, StackPath::cpu_reference);
  const StumpsByRepresentation stumps = random_stumps(a, 24, 8);
  const std::vector<std::vector<CandidateOffset>> modes = {stereo_candidates(-2, 9), flow_candidates(4, 2), {{0, 0}}};
  for (const auto& candidates : modes)
    for (const int band : {1, 5, 0}) {
      SCOPED_TRACE(std::to_string(candidates.size()) + " candidates, band " + std::to_string(band));
      EXPECT_EQ(volume(a, b, stumps, candidates, band, nullptr, CpuEvaluation::fast),
                volume(a, b, stumps, candidates, 7, nullptr, CpuEvaluation::reference));
    }
}

// The stereo kernels of the fast CPU path called directly, both compiled variants, on
// every representation: candidate ranges wider than one register pass (9 vectors) and
// than the image, d_min < 0, blocks of stumps beyond one (40 per representation),
// rectangles over every border, bands that start mid-image.
TEST(CostVolumeFastCpu, StereoKernelsMatchReferenceOnWideRanges) {
  const Pair pair = make_pair(53, 37, 3);
  const RepresentationStack a(pair.left, pair.config, StackPath::cpu_reference);
  const RepresentationStack b(pair.right, pair.config, StackPath::cpu_reference);
  const StumpsByRepresentation stumps = random_stumps(a, 40, 9);
  for (const auto& [d_min, d_max] : {std::pair{-7, 62}, std::pair{3, 3}, std::pair{-60, -50}})
    for (int r = 0; r < kRepresentations; ++r) {
      const auto rep = static_cast<Representation>(r);
      const RepresentationPair planes{&a.host_integral(rep), &b.host_integral(rep),
                                      rep == Representation::texton_mean ? 1 : a.cell()};
      const std::vector<CandidateOffset> candidates = stereo_candidates(d_min, d_max);
      const int row_begin = 3, row_end = 31;
      const std::size_t size = static_cast<std::size_t>(row_end - row_begin) * 53u * candidates.size();
      std::vector<std::int32_t> reference(size, 7), best(size, 7), baseline(size, 7);  // adds to what is there
      const auto& list = stumps[static_cast<std::size_t>(r)];
      accumulate_stumps_ref(planes, 53, 37, list, candidates, row_begin, row_end, reference);
      accumulate_stumps_fast(planes, 53, 37, list, candidates, row_begin, row_end, best, FastCpuKernel::best);
      accumulate_stumps_fast(planes, 53, 37, list, candidates, row_begin, row_end, baseline, FastCpuKernel::baseline);
      SCOPED_TRACE(std::string(representation_name(rep)) + " d " + std::to_string(d_min) + ".." + std::to_string(d_max));
      EXPECT_EQ(best, reference);
      EXPECT_EQ(baseline, reference);
    }
}

// The vectorised border crops of the stereo path (x2 cropped by the left border, x by
// the right one) against the reference: rectangles from far left of the pixel to far
// right of it and from one column to wider than the image, on odd widths, for cell 1
// (texton_mean) and cell 4 (bags of words), signed and absolute, with candidate ranges
// that start below 0, end beyond the image, and do not fill the last vector.
TEST(CostVolumeFastCpu, CroppedCandidatesMatchReferenceAtBothBorders) {
  for (const auto& [width, height] : {std::pair{61, 19}, std::pair{45, 13}}) {
    const Pair pair = make_pair(width, height, 4);
    const RepresentationStack a(pair.left, pair.config, StackPath::cpu_reference);
    const RepresentationStack b(pair.right, pair.config, StackPath::cpu_reference);
    StumpsByRepresentation stumps = random_stumps(a, 80, 31);
    for (int r = 0; r < kRepresentations; ++r) {
      const bool pixels = static_cast<Representation>(r) == Representation::texton_mean;
      const std::vector<int> starts = pixels ? std::vector<int>{-70, -31, -24, -9, -1, 0, 2, 17, 40, 59}
                                             : std::vector<int>{-17, -8, -5, -1, 0, 1, 6, 11, 15};
      const std::vector<int> sizes = pixels ? std::vector<int>{1, 3, 12, 24, 50, 130} : std::vector<int>{1, 2, 5, 8, 20};
      auto& list = stumps[static_cast<std::size_t>(r)];
      for (std::size_t i = 0; i < list.size(); ++i) {  // every start with every size, in turn
        list[i].rect.x0 = starts[i % starts.size()];
        list[i].rect.x1 = list[i].rect.x0 + sizes[(i / starts.size()) % sizes.size()];
        list[i].absolute = (i / 2) % 2 == 1;
        if (list[i].absolute) list[i].threshold = std::fabs(list[i].threshold);
      }
    }
    for (const auto& [d_min, d_max] : {std::pair{0, 63}, std::pair{-5, 40}, std::pair{-3, 70}, std::pair{1, 13}})
      for (int r = 0; r < kRepresentations; ++r) {
        const auto rep = static_cast<Representation>(r);
        const RepresentationPair planes{&a.host_integral(rep), &b.host_integral(rep),
                                        rep == Representation::texton_mean ? 1 : a.cell()};
        const std::vector<CandidateOffset> candidates = stereo_candidates(d_min, d_max);
        const std::size_t size = static_cast<std::size_t>(height) * static_cast<std::size_t>(width) * candidates.size();
        std::vector<std::int32_t> reference(size, -3), best(size, -3), baseline(size, -3);
        const auto& list = stumps[static_cast<std::size_t>(r)];
        accumulate_stumps_ref(planes, width, height, list, candidates, 0, height, reference);
        accumulate_stumps_fast(planes, width, height, list, candidates, 0, height, best, FastCpuKernel::best);
        accumulate_stumps_fast(planes, width, height, list, candidates, 0, height, baseline, FastCpuKernel::baseline);
        SCOPED_TRACE(std::to_string(width) + " wide, " + std::string(representation_name(rep)) + " d " +
                     std::to_string(d_min) + ".." + std::to_string(d_max));
        EXPECT_EQ(best, reference);
        EXPECT_EQ(baseline, reference);
      }
  }
}

// A stack configured to leave out bags of words (StackConfig::computed_bags, what
// evaluation does for the bags no stump reads) gives the full stack's volume for stumps
// on the rest, bit for bit on the fast CPU path and on the device, and rejects a stump
// on a bag it left out.
TEST_F(CostVolumeEquivalence, LeavingOutUnreadBagsKeepsTheVolume) {
  const Pair pair = make_pair(53, 37, 3);
  StackConfig partial = pair.config;
  partial.computed_bags = {false, true, false, false};  // SIFT words only
  const std::vector<CandidateOffset> candidates = stereo_candidates(-2, 9);
  for (const StackPath path : {StackPath::cpu_fast, StackPath::device}) {
    SCOPED_TRACE(path == StackPath::device ? "device" : "fast CPU");
    const vk::Context* context = path == StackPath::device ? &vulkan() : nullptr;
    const RepresentationStack full1(pair.left, pair.config, path, context), full2(pair.right, pair.config, path, context);
    RepresentationStack part1(pair.left, partial, path, context), part2(pair.right, partial, path, context);
    EXPECT_EQ(part1.shape(Representation::texton_words).channels, 0);
    EXPECT_EQ(part1.shape(Representation::sift_words).channels, full1.shape(Representation::sift_words).channels);
    // The grid is still there: the device's cell passes size themselves by it.
    EXPECT_EQ(part1.shape(Representation::ltp_words).grid_width(), full1.shape(Representation::ltp_words).grid_width());

    StumpsByRepresentation stumps = random_stumps(full1, 24, 8);
    for (int r = 0; r < kBagsOfWords; ++r)
      if (!partial.computed_bags[static_cast<std::size_t>(r)]) stumps[static_cast<std::size_t>(r)].clear();
    const CpuEvaluation fast = CpuEvaluation::fast;
    const std::vector<std::int32_t> expected = volume(full1, full2, stumps, candidates, 6, nullptr, fast);
    const std::vector<std::int32_t> got = volume(part1, part2, stumps, candidates, 6, nullptr, fast);
    ASSERT_EQ(got.size(), expected.size());
    EXPECT_TRUE(got == expected);

    StumpsByRepresentation unread = stumps;
    unread[static_cast<std::size_t>(Representation::ltp_words)].push_back(stumps[static_cast<std::size_t>(Representation::sift_words)].front());
    EXPECT_THROW(volume(part1, part2, unread, candidates, 6, nullptr, fast), std::out_of_range);
    const std::vector<StackQuery> query{{Representation::texton_words, 5, 5, {0, 0, 1, 1}, 0}};
    EXPECT_THROW(part1.box_sums(query), std::out_of_range);
  }
}

// Without a stump that can fire (a = 0), every inside candidate scores sum of b.
TEST_F(CostVolumeEquivalence, StumpFreeModelScoresSumOfB) {
  const Pair pair = make_pair(21, 13, 2);
  const RepresentationStack a(pair.left, pair.config, StackPath::device, &vulkan());
  const RepresentationStack b(pair.right, pair.config, StackPath::device, &vulkan());
  StumpsByRepresentation stumps = random_stumps(a, 5, 6);
  std::int32_t sum_b = 0;
  for (auto& list : stumps)
    for (StumpSpec& s : list) {
      s.a = 0;
      sum_b += s.b;
    }
  const std::vector<CandidateOffset> candidates = stereo_candidates(0, 4);
  const std::vector<std::int32_t> v = volume(a, b, stumps, candidates, 0);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        const std::int32_t got = v[(static_cast<std::size_t>(y * a.width() + x)) * candidates.size() + c];
        EXPECT_EQ(got, candidate_inside(x, y, candidates[c], a.width(), a.height()) ? sum_b : 0) << x << "," << y << "," << c;
      }
}

// One average-feature stump, computed by hand from the fixed-point responses.
TEST(CostVolumeReference, OneStumpMatchesHandComputation) {
  const Pair pair = make_pair(19, 11, 1);
  StackIntermediates m1, m2;
  const RepresentationStack a(pair.left, pair.config, StackPath::cpu_reference, nullptr, nullptr, 0, &m1);
  const RepresentationStack b(pair.right, pair.config, StackPath::cpu_reference, nullptr, nullptr, 0, &m2);
  StumpSpec s;
  s.rect = {-2, -1, 3, 2};  // 5 x 3 around the pixel, cropped near the borders
  s.channel = 13;           // L_dx2
  s.threshold = 0.5f * static_cast<float>(a.texton_scale());
  s.a = 3 * 65536;
  s.b = -65536;
  for (const bool absolute : {false, true}) {
    SCOPED_TRACE(absolute ? "absolute" : "signed");
    s.absolute = absolute;
    StumpsByRepresentation stumps;
    stumps[static_cast<std::size_t>(Representation::texton_mean)].push_back(s);
    const std::vector<CandidateOffset> candidates = stereo_candidates(0, 3);
    const std::vector<std::int32_t> v = volume(a, b, stumps, candidates, 4);
    const auto value = [&](const StackIntermediates& m, int x, int y) {
      return static_cast<std::int64_t>(m.average_values.plane(13)[static_cast<std::size_t>(y * 19 + x)]);
    };
    for (int y = 0; y < 11; ++y)
      for (int x = 0; x < 19; ++x)
        for (std::size_t c = 0; c < candidates.size(); ++c) {
          const int x2 = x + candidates[c].dx;
          std::int32_t expected = 0;
          if (x2 >= 0) {
            std::int64_t s1 = 0, s2 = 0, area = 0;
            for (int dy = s.rect.y0; dy < s.rect.y1; ++dy)
              for (int dx = s.rect.x0; dx < s.rect.x1; ++dx) {
                // The common window: offsets inside the image at both
                // positions.
                if (y + dy < 0 || y + dy >= 11 || x + dx < 0 || x + dx >= 19 || x2 + dx < 0 || x2 + dx >= 19) continue;
                s1 += value(m1, x + dx, y + dy);
                s2 += value(m2, x2 + dx, y + dy);
                ++area;
              }
            const float difference = static_cast<float>(s1) - static_cast<float>(s2);
            const bool fires =
                area > 0 && (absolute ? std::fabs(difference) : difference) > s.threshold * static_cast<float>(area);
            expected = fires ? s.a + s.b : s.b;
          }
          ASSERT_EQ(v[(static_cast<std::size_t>(y * 19 + x)) * candidates.size() + c], expected)
              << x << "," << y << "," << c;
        }
  }
}

} // namespace
} // namespace matchboost
