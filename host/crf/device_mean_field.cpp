#include "host/crf/device_mean_field.hpp"

#include "crf_messages.inc"
#include "host/crf/device_transfer.hpp"
#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace matchboost {

namespace {

struct MessagesPush {
  std::uint32_t first_pixel, pixels;
  std::int32_t labels, target_range, width, height;
  float sigma2;
  std::uint32_t planar;
};
struct GridMessagesPush {
  std::uint32_t pixels;
  std::int32_t labels, target_range, label_columns;
  float sigma2;
  std::uint32_t axis;
};
struct UpdatePush {
  std::uint32_t pixels;
  std::int32_t labels;
  float weight;
  std::uint32_t use_messages;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of crf_messages.comp, crf_grid_messages.comp, crf_update.comp
constexpr std::uint32_t kMoments = 6;     // Q, xQ, yQ, x²Q, xyQ, y²Q (kernels_ref/mean_field.hpp)

std::uint32_t groups_for(std::size_t items) { return static_cast<std::uint32_t>((items + kGroupSize - 1) / kGroupSize); }

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

std::uint32_t loop_budget_of(const vk::Context& context, std::uint32_t requested) {
  if (requested != 0) return requested;
  const std::uint32_t device = context.info().max_shader_loop_iterations;
  return device != 0 ? device : std::numeric_limits<std::uint32_t>::max();
}

}  // namespace

DeviceMeanField::DeviceMeanField(const vk::Context& context, const CrfImage& image, int labels, const CrfParams& params,
                                 std::uint64_t binding_limit, std::uint32_t loop_budget)
    : context_(context),
      width_(image.width),
      height_(image.height),
      labels_(labels),
      colour_(image.colour.begin(), image.colour.end()),
      params_(params),
      moments_(params.planarity ? kMoments : 1),
      messages_pipeline_(context, {"crf_messages", 3, sizeof(MessagesPush), {},
                                   {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_SFLOAT),
                                    vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32G32_SFLOAT)}}),
      grid_messages_pipeline_(context, {"crf_grid_messages", 2, sizeof(GridMessagesPush), {},
                                        {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_SFLOAT)}}),
      update_pipeline_(context, {"crf_update", 4, sizeof(UpdatePush), {},
                                 {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32_SFLOAT),
                                  vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32_SFLOAT)}}) {
  const std::size_t n = image.pixels();
  if (labels < 1 || image.width < 1 || image.height < 1 || image.colour.size() != 3 * n)
    throw std::invalid_argument("device mean field: an image of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " pixels needs 3 colour values a pixel and at least one label");
  if (params.iterations < 0) throw std::invalid_argument("device mean field: negative iteration count");
  const auto ul = static_cast<std::size_t>(labels);
  {
    const PermutohedralLattice lattice(crf_features(image, params), 5);  // validates the kernel widths
    lattice_ = std::make_unique<DeviceLattice>(context, lattice, moments_ * ul * sizeof(float), binding_limit,
                                               loop_budget);
  }
  chunks_ = lattice_->chunks();

  // Loop budgets per invocation: the update runs 3 passes over the labels; a message
  // invocation zeroes its target range, walks every source label and adds at most
  // range targets for each, (labels + 1) x (range + 1) iterations in all.
  const std::uint64_t budget = loop_budget_of(context, loop_budget);
  if (3 * static_cast<std::uint64_t>(labels) + 3 > budget)
    throw std::runtime_error("device mean field: " + std::to_string(labels) + " labels need " +
                             std::to_string(3 * labels + 3) + " loop iterations per pixel, above the device's limit of " +
                             std::to_string(budget) + "; use the CPU reference");
  if (params.label_columns > 0) {
    // A grid target gathers 2 reach + 1 sources along one axis per pass
    // (shaders/crf/crf_grid_messages.comp).
    if (params.planarity || labels % params.label_columns != 0)
      throw std::invalid_argument("device mean field: " + std::to_string(labels) + " labels are no grid " +
                                  std::to_string(params.label_columns) + " wide without planes");
    const auto reach = static_cast<std::uint64_t>(std::floor(MB_CRF_TRUNCATION * params.sigma_pln));
    const std::uint64_t window = 2 * reach + 2;  // its loop iterations, the exit test included
    target_range_ = budget / window < 2 ? 0 : static_cast<int>(std::min<std::uint64_t>(ul, budget / window - 1));
  } else {
    target_range_ = static_cast<int>(std::min<std::uint64_t>(ul, budget / (ul + 1) - 1));
  }
  if (target_range_ < 1)
    throw std::runtime_error("device mean field: " + std::to_string(labels) + " labels exceed the loop budget of the messages");
  if (n * 2 * sizeof(float) > effective_binding_limit(context.info().largest_binding(), binding_limit))
    throw std::runtime_error("device mean field: the slopes of " + std::to_string(n) + " pixels exceed one storage binding");

  const auto blocks_per_moment = static_cast<std::uint32_t>((labels + lattice_->block_channels() - 1) / lattice_->block_channels());
  const auto chunk_count = static_cast<std::uint32_t>(chunks_.count());
  const std::uint32_t message_passes = params.label_columns > 0 ? 2 : 1;  // dispatches per chunk (record_messages)
  stream_ = std::make_unique<vk::CommandStream>(
      context, moments_ * blocks_per_moment * lattice_->dispatches_per_block() + (message_passes + 1) * chunk_count + 8);

  const std::size_t volume_bytes = n * ul * sizeof(float);
  unary_ = vk::Buffer(context, volume_bytes, vk::MemoryUse::device);
  q_ = vk::Buffer(context, volume_bytes, vk::MemoryUse::device);
  messages_ = vk::Buffer(context, volume_bytes, vk::MemoryUse::device);
  filtered_ = vk::Buffer(context, moments_ * volume_bytes, vk::MemoryUse::device);
  slopes_ = vk::Buffer(context, n * 2 * sizeof(float), vk::MemoryUse::device);
  decisions_ = vk::Buffer(context, n * sizeof(Decision), vk::MemoryUse::device);
  slopes_upload_ = vk::Buffer(context, n * 2 * sizeof(float), vk::MemoryUse::upload);
  decisions_download_ = vk::Buffer(context, n * sizeof(Decision), vk::MemoryUse::download);
}

DeviceMeanField::~DeviceMeanField() = default;

void DeviceMeanField::record_messages() {
  if (params_.label_columns > 0) {
    record_grid_messages();
    return;
  }
  const auto ul = static_cast<std::size_t>(labels_);
  for (std::size_t chunk = 0; chunk < chunks_.count(); ++chunk) {
    const std::size_t first = chunks_.first(chunk), size = chunks_.size(chunk);
    const MessagesPush push{static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(size), labels_, target_range_,
                            width_, height_, params_.sigma_pln * params_.sigma_pln, params_.planarity ? 1u : 0u};
    const std::size_t filtered_stride = moments_ * ul * sizeof(float), stride = ul * sizeof(float);
    const std::array<vk::BufferRange, 3> bindings{{{&filtered_, first * filtered_stride, size * filtered_stride},
                                                   {&slopes_},
                                                   {&messages_, first * stride, size * stride}}};
    const auto ranges = static_cast<std::uint32_t>((labels_ + target_range_ - 1) / target_range_);
    stream_->dispatch(messages_pipeline_, bindings, &push, sizeof push, {groups_for(size), ranges, 1}, "crf_messages");
  }
}

void DeviceMeanField::record_grid_messages() {
  const std::size_t stride = static_cast<std::size_t>(labels_) * sizeof(float);
  const auto ranges = static_cast<std::uint32_t>((labels_ + target_range_ - 1) / target_range_);
  // Along the grid rows from the filtered masses into messages_, then along the grid
  // columns back into filtered_ (spent by then), where the update reads the messages.
  const std::array<std::pair<vk::Buffer*, vk::Buffer*>, 2> passes{{{&filtered_, &messages_}, {&messages_, &filtered_}}};
  for (std::uint32_t axis = 0; axis < passes.size(); ++axis) {
    for (std::size_t chunk = 0; chunk < chunks_.count(); ++chunk) {
      const std::size_t first = chunks_.first(chunk), size = chunks_.size(chunk);
      const GridMessagesPush push{static_cast<std::uint32_t>(size), labels_, target_range_, params_.label_columns,
                                  params_.sigma_pln * params_.sigma_pln, axis};
      const std::array<vk::BufferRange, 2> bindings{{{passes[axis].first, first * stride, size * stride},
                                                     {passes[axis].second, first * stride, size * stride}}};
      stream_->dispatch(grid_messages_pipeline_, bindings, &push, sizeof push, {groups_for(size), ranges, 1},
                        "crf_grid_messages");
    }
    if (axis == 0) stream_->barrier();
  }
}

vk::Buffer& DeviceMeanField::messages() { return params_.label_columns > 0 ? filtered_ : messages_; }

void DeviceMeanField::record_update(bool use_messages) {
  const std::size_t stride = static_cast<std::size_t>(labels_) * sizeof(float);
  for (std::size_t chunk = 0; chunk < chunks_.count(); ++chunk) {
    const std::size_t first = chunks_.first(chunk), size = chunks_.size(chunk);
    const UpdatePush push{static_cast<std::uint32_t>(size), labels_, params_.weight, use_messages ? 1u : 0u};
    const std::array<vk::BufferRange, 4> bindings{{{&unary_, first * stride, size * stride},
                                                   {&messages(), first * stride, size * stride},
                                                   {&q_, first * stride, size * stride},
                                                   {&decisions_, first * sizeof(Decision), size * sizeof(Decision)}}};
    stream_->dispatch(update_pipeline_, bindings, &push, sizeof push, {groups_for(size), 1, 1}, "crf_update");
  }
}

double DeviceMeanField::submit() {
  stream_->submit_and_wait();
  double kernels = 0.0;
  for (const vk::KernelTime& t : stream_->times())
    if (t.label.find("upload") == std::string::npos && t.label.find("download") == std::string::npos) kernels += t.ms;
  return kernels;
}

MeanFieldResult DeviceMeanField::run(std::span<const float> unary, const PlaneFit& planes) {
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  const auto ul = static_cast<std::size_t>(labels_);
  if (unary.size() != n * ul)
    throw std::invalid_argument("device mean field: the unary is not " + std::to_string(width_) + " x " +
                                std::to_string(height_) + " x " + std::to_string(labels_));
  stats_ = {};
  const PlaneFit fit_planes = planes ? planes : ransac_plane_fit({width_, height_, colour_}, params_);
  MeanFieldResult result;
  const std::size_t volume_bytes = n * ul * sizeof(float);
  std::vector<int> labels(n);
  float change = 0.0f;
  // The decisions of the last update: the largest marginal change and the argmax labels.
  const auto read_decisions = [&] {
    decisions_download_.invalidate(0, n * sizeof(Decision));
    const auto* d = static_cast<const Decision*>(decisions_download_.mapped());
    change = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
      change = std::max(change, d[i].change);
      labels[i] = d[i].label;
    }
  };
  const auto record_decisions_download = [&] {
    stream_->barrier();
    stream_->copy(decisions_, 0, decisions_download_, 0, n * sizeof(Decision), "decisions download");
    stream_->barrier();
  };

  {  // Q = softmax(-U)
    vk::Buffer upload(context_, volume_bytes, vk::MemoryUse::upload);
    std::memcpy(upload.mapped(), unary.data(), volume_bytes);
    upload.flush(0, volume_bytes);
    stream_->begin();
    stream_->copy(upload, 0, unary_, 0, volume_bytes, "unary upload");
    stream_->fill_zero(q_, 0, volume_bytes);
    stream_->barrier();
    record_update(false);
    record_decisions_download();
    submit();
    read_decisions();
  }

  const auto blocks = lattice_->block_channels();
  for (int it = 0; it < params_.iterations; ++it) {
    const auto start = Clock::now();
    double planes_ms = 0.0, round_trip_ms = 0.0;
    stream_->begin();
    if (params_.planarity) {
      const auto fit_start = Clock::now();
      const std::vector<float> slopes = fit_planes(it, labels);
      planes_ms = ms_since(fit_start);
      if (slopes.size() != 2 * n)
        throw std::invalid_argument("device mean field: the plane fit gave " + std::to_string(slopes.size()) +
                                    " slopes for " + std::to_string(n) + " pixels");
      const auto copy_start = Clock::now();
      std::memcpy(slopes_upload_.mapped(), slopes.data(), slopes.size() * sizeof(float));
      slopes_upload_.flush(0, slopes.size() * sizeof(float));
      round_trip_ms += ms_since(copy_start);
      stream_->copy(slopes_upload_, 0, slopes_, 0, slopes.size() * sizeof(float), "slopes upload");
      stream_->barrier();
    }
    for (std::uint32_t k = 0; k < moments_; ++k)
      for (int first = 0; first < labels_; first += blocks) {
        const auto count = static_cast<std::uint32_t>(std::min(blocks, labels_ - first));
        lattice_->record(*stream_, {&q_, static_cast<std::uint32_t>(ul), static_cast<std::uint32_t>(first), &filtered_,
                                   static_cast<std::uint32_t>(moments_ * ul), static_cast<std::uint32_t>(k * ul + static_cast<std::size_t>(first)),
                                   count, static_cast<int>(k), width_, height_});
        stream_->barrier();
      }
    record_messages();
    stream_->barrier();
    record_update(true);
    record_decisions_download();
    stats_.kernels_ms.push_back(submit());
    for (const vk::KernelTime& t : stream_->times())
      if (t.label == "slopes upload" || t.label == "decisions download") round_trip_ms += t.ms;
    const auto read_start = Clock::now();
    read_decisions();
    round_trip_ms += ms_since(read_start);
    stats_.planes_ms.push_back(planes_ms);
    stats_.round_trip_ms.push_back(round_trip_ms);
    result.iteration_ms.push_back(ms_since(start));
    result.changes.push_back(change);
    ++result.iterations;
    if (change < params_.convergence) break;
  }

  result.q.resize(n * ul);
  download_from_device(context_, *stream_, q_, std::as_writable_bytes(std::span(result.q)));
  return result;
}

}  // namespace matchboost
