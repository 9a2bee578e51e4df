#pragma once
// The stages `matchboost bench` measures, each on the CPU reference and the device in
// the same run, every device result checked against the reference.

#include "host/pipeline/compute_path.hpp"
#include "host/stack/representation_stack.hpp"
#include "host/vk/context.hpp"
#include "tools/bench_rows.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace matchboost::tools {

struct IntegralBenchOptions {
  int channels = 17;         // full-resolution channels
  int grid_channels = 512;   // channels on the cell grid
  int cell = 4;
  int repeat = 3;
};

// Integral images of both images of a pair, on stand-in channels (colour component
// c mod 3 in channel c: the cost does not depend on the values). Median of `repeat`.
std::vector<BenchRow> bench_integral_images(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                            const IntegralBenchOptions& options);

// The representation stack of one image built on both paths: the descriptor stages
// (CPU in both), soft assignment and bag-of-words / average-feature integral images.
// One run per path. Throws if the device's average features differ from the
// reference's or its soft assignments disagree beyond near-ties.
std::vector<BenchRow> bench_representation_stack(const vk::Context& context, const cv::Mat& image,
                                                 const StackConfig& config);

}  // namespace matchboost::tools

namespace matchboost::tools {

struct CostVolumeBenchOptions {
  int disparities = 16;
  int stumps = 100;
  // > 0: the reference is timed (and the other paths checked) on this many first rows
  // only, for sizes where the whole reference volume would take too long.
  int reference_rows = 0;
};

// Stereo cost volume of the pair with a seeded random model over `config`'s
// vocabularies: the reference and the Vulkan path on their own stacks, timed for the
// stump evaluation alone; rates in pixels, candidates and stump evaluations per second.
std::vector<BenchRow> bench_cost_volume(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                        const StackConfig& config, const CostVolumeBenchOptions& options);

}  // namespace matchboost::tools

namespace matchboost::tools {

struct CrfBenchOptions {
  int labels = 64;
  int iterations = 3;
  int flow_range = 12;                 // 0: no flow variant
  cv::Size flow_size{256, 109};        // its top-left crop of the pair, within the pair
};

// Mean-field iterations of the stereo CRF (host/crf/stereo_crf.hpp) on the pair with an
// absolute-difference cost volume over `labels` disparities, without and with local
// planarity: median ms per iteration (wall time, plane fit included) and pixel-labels per
// second, CPU reference and Vulkan device; the device row also gives the median CPU plane
// fit, the labels/slopes round trip around it and the kernels' GPU time. With a flow
// range, also the flow CRF over the (2 range + 1)² vectors of that range (a label grid)
// on the top-left flow_size of the pair, the right image as the second frame. Throws if
// the device's marginals disagree with the reference's (host/crf/marginal_agreement.hpp).
std::vector<BenchRow> bench_crf(const vk::Context& context, const cv::Mat& left, const cv::Mat& right,
                                const CrfBenchOptions& options);

}  // namespace matchboost::tools

namespace matchboost::tools {

struct EndToEndBenchOptions {
  int disparities = 16;
  int stumps = 100;
  std::string device;  // as vk::ContextOptions::device
  bool validation = false;
  // The paths to run, in this order. Without the reference, the fast CPU volume is not
  // compared with it (the suite proves the two equal); at the paper's sizes the reference
  // takes minutes.
  std::vector<ComputePath> paths = {ComputePath::reference, ComputePath::cpu, ComputePath::vulkan};
};

// A stereo pair end to end, as `matchboost stereo` computes it: the representation
// stacks of both images, the cost volume over disparities 0 .. D-1 with a seeded random
// model of `stumps` stumps, and the winner-take-all disparity, through a Matcher on each
// path of `paths` (reference, fast CPU, Vulkan). Rows give the total and, in their JSON,
// each stage's ms. Throws unless the fast CPU volume equals the reference's bit for bit
// (when both run) and the Vulkan volume equals the fast CPU path's (itself equal to the
// reference's) evaluated on the device's own integral images.
std::vector<BenchRow> bench_end_to_end(const cv::Mat& left, const cv::Mat& right, const StackConfig& config,
                                       const EndToEndBenchOptions& options);

struct FlowEndToEndBenchOptions {
  std::string model_path;  // a flow model (the bench's default: the shipped one)
  double scale = 0.25;     // the matching scale
  int flow_range = 12;     // at the matching scale
  bool crf = false;
  std::string device;
  bool validation = false;
  std::vector<ComputePath> paths = {ComputePath::cpu};
};

// Optical flow end to end, as `matchboost flow` computes it: the frames resized to the
// matching scale, both representation stacks, the cost volume over the flow candidates,
// its fusion with census, the winner-take-all flow and inverse matching (with the CRF
// when asked), the refinement to the frames' size, DIS's flow and the fusion with it, on
// each path of `paths`. Rows give
// the total and, in their JSON, each stage's ms. Throws unless the refined flow has the
// frames' size and, on Vulkan, the volume equals the fast CPU path's on the device's
// integral images.
std::vector<BenchRow> bench_flow_end_to_end(const cv::Mat& first, const cv::Mat& second,
                                            const FlowEndToEndBenchOptions& options);

}  // namespace matchboost::tools

namespace matchboost::tools {

// SGM's aggregation of the pair's 9 x 7 census cost over 0 .. disparities - 1: the
// reference, the fast CPU path and the Vulkan device of `context` (throws unless all are
// equal; the device's rows are its second run, the pipelines built), with 8-path updates
// per second; then the whole census + SGM chain (host/sgm/sgm_stereo.hpp) on the CPU and
// on the device (throws unless their disparities are equal) and OpenCV's
// StereoSGBM (MODE_SGBM, the baseline's parameters) on the same pair, wall times. CPU
// rows: the median of `repeat` runs after an untimed one.
std::vector<BenchRow> bench_sgm(const vk::Context& context, const cv::Mat& left, const cv::Mat& right, int disparities,
                                int repeat);

}  // namespace matchboost::tools
