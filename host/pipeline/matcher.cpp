#include "host/pipeline/matcher.hpp"

#include "host/stumps/classifier.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace matchboost {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

MatcherOptions matcher_options(const PathChoice& choice, bool validation) {
  return {choice.path, choice.devices.empty() ? std::string() : choice.devices.front(), validation};
}

std::vector<CandidateOffset> stereo_candidates(int d_min, int d_max) {
  if (d_max < d_min) throw std::invalid_argument("stereo candidates: the largest disparity is below the smallest");
  std::vector<CandidateOffset> out;
  for (int d = d_min; d <= d_max; ++d) out.push_back({-d, 0});
  return out;
}

std::vector<CandidateOffset> flow_candidates(int range, int stride) {
  if (range < 0 || stride < 1) throw std::invalid_argument("flow candidates: range must be >= 0 and stride >= 1");
  const int steps = 2 * (range / stride) + 1, first = -(range / stride) * stride;
  std::vector<CandidateOffset> out;
  for (int j = 0; j < steps; ++j)
    for (int i = 0; i < steps; ++i) out.push_back({first + i * stride, first + j * stride});
  return out;
}

int flow_grid_side(std::span<const CandidateOffset> candidates) {
  const auto side = static_cast<std::size_t>(std::lround(std::sqrt(static_cast<double>(candidates.size()))));
  if (side == 0 || side * side != candidates.size()) return 0;
  const CandidateOffset origin = candidates[0];
  const int step_x = side > 1 ? candidates[1].dx - origin.dx : 1, step_y = side > 1 ? candidates[side].dy - origin.dy : 1;
  if (step_x < 1 || step_y < 1) return 0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const auto column = static_cast<int>(k % side), row = static_cast<int>(k / side);
    if (candidates[k].dx != origin.dx + column * step_x || candidates[k].dy != origin.dy + row * step_y) return 0;
  }
  return static_cast<int>(side);
}

void check_candidates_fit(std::span<const CandidateOffset> candidates, int width, int height) {
  for (const CandidateOffset& c : candidates)
    if (std::abs(c.dx) >= width || std::abs(c.dy) >= height)
      throw std::invalid_argument("the candidate range is wider than the " + std::to_string(width) + "x" +
                                  std::to_string(height) + " image: offset (" + std::to_string(c.dx) + ", " +
                                  std::to_string(c.dy) + ") leaves it at every pixel");
}

Matcher::Matcher(model::Model model, const MatcherOptions& options)
    : model_(std::move(model)), options_(options), config_(stack_config_to_evaluate(model_)) {
  model::validate(model_);
  if (options_.path == ComputePath::vulkan)
    context_ = std::make_unique<vk::Context>(vk::ContextOptions{options_.device, options_.validation});
}

Matcher::~Matcher() = default;

std::vector<std::string> Matcher::take_validation_messages() const {
  return context_ ? context_->take_validation_messages() : std::vector<std::string>{};
}

PreparedPair Matcher::prepare(const cv::Mat& first, const cv::Mat& second) const {
  if (first.type() != CV_8UC3 || second.type() != CV_8UC3)
    throw std::invalid_argument("matcher: both images must be 8-bit, 3 channels");
  if (first.size() != second.size())
    throw std::invalid_argument("matcher: the images differ in size (" + std::to_string(first.cols) + "x" +
                                std::to_string(first.rows) + " and " + std::to_string(second.cols) + "x" +
                                std::to_string(second.rows) + ")");
  const auto start = std::chrono::steady_clock::now();
  const StackPath stack_path = options_.path == ComputePath::vulkan     ? StackPath::device
                               : options_.path == ComputePath::cpu ? StackPath::cpu_fast
                                                                           : StackPath::cpu_reference;
  PreparedPair pair{RepresentationStack(first, config_, stack_path, context_.get()),
                    RepresentationStack(second, config_, stack_path, context_.get()), 0.0};
  pair.features_ms = ms_since(start);
  return pair;
}

std::vector<float> Matcher::cost_volume(const cv::Mat& first, const cv::Mat& second,
                                        std::span<const CandidateOffset> candidates, const BandProgress& progress,
                                        MatchTimings* timings) const {
  if (candidates.empty()) throw std::invalid_argument("matcher: no candidates");
  const PreparedPair pair = prepare(first, second);
  return cost_volume(pair, candidates, progress, timings);
}

std::vector<float> Matcher::cost_volume(const PreparedPair& pair, std::span<const CandidateOffset> candidates,
                                        const BandProgress& progress, MatchTimings* timings) const {
  if (candidates.empty()) throw std::invalid_argument("matcher: no candidates");
  const RepresentationStack &stack1 = pair.first, &stack2 = pair.second;
  if ((stack1.path() == StackPath::device) != (options_.path == ComputePath::vulkan))
    throw std::invalid_argument("matcher: the pair was prepared for another evaluation path");
  if (timings) timings->features_ms = pair.features_ms;

  const auto start = std::chrono::steady_clock::now();
  const int width = pair.width(), height = pair.height();
  const std::size_t per_row = static_cast<std::size_t>(width) * candidates.size();
  std::vector<float> cost(per_row * static_cast<std::size_t>(height));
  const float unit = static_cast<float>(model::kStumpOne);
  compute_cost_volume(
      stack1, stack2, stumps_for(model_, stack1), candidates,
      [&](int row_begin, int row_end, std::span<const std::int32_t> acc) {
        float* out = cost.data() + static_cast<std::size_t>(row_begin) * per_row;
        std::size_t i = 0;
        for (int y = row_begin; y < row_end; ++y)
          for (int x = 0; x < width; ++x)
            for (const CandidateOffset& c : candidates) {
              *out++ = candidate_inside(x, y, c, width, height) ? -static_cast<float>(acc[i]) / unit
                                                                : std::numeric_limits<float>::quiet_NaN();
              ++i;
            }
        if (progress) progress(row_begin, row_end);
      },
      context_.get(), 0, 0, nullptr,
      options_.path == ComputePath::cpu ? CpuEvaluation::fast : CpuEvaluation::reference);
  if (timings) timings->volume_ms = ms_since(start);
  return cost;
}

}  // namespace matchboost
