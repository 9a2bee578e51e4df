#include "host/stack/representation_stack.hpp"

#include "host/stack/bow_cells.hpp"
#include "host/stack/channel_chunks.hpp"
#include "host/stack/integral.hpp"
#include "host/stack/soft_assign.hpp"
#include "host/stack/soft_assign_fast.hpp"
#include "host/vk/command_stream.hpp"
#include "kernels_ref/bow_cells.hpp"
#include "kernels_ref/soft_assign.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace matchboost {

struct RepresentationStack::DeviceChunk {
  std::uint32_t first = 0;  // first channel held
  std::uint32_t count = 0;
  vk::Buffer sums;          // `count` integral planes
};

namespace {

class Stopwatch {
 public:
  explicit Stopwatch(std::vector<StageTime>* times) : times_(times) {}
  // Records the time since the last lap (or construction) under `stage`.
  void lap(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    if (times_) times_->push_back({stage, std::chrono::duration<double, std::milli>(now - last_).count()});
    last_ = now;
  }

 private:
  std::vector<StageTime>* times_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Descriptors in the vocabulary's scaled space (Codebook::dim_scale), or unchanged.
features::DescriptorImage scaled_for(const codebook::Codebook& c, features::DescriptorImage d) {
  if (c.dim_scale.empty()) return d;
  if (c.dim_scale.size() != static_cast<std::size_t>(d.dims))
    throw std::invalid_argument("codebook '" + c.descriptor + "' scales " + std::to_string(c.dim_scale.size()) +
                                " dims, the descriptor has " + std::to_string(d.dims));
  for (std::size_t i = 0; i < d.data.size(); ++i) d.data[i] *= c.dim_scale[i % c.dim_scale.size()];
  return d;
}

WordCentres centres_of(const codebook::Codebook& c, int bag, int dims) {
  if (c.dims != dims)
    throw std::invalid_argument(std::string(representation_name(static_cast<Representation>(bag))) + ": codebook '" +
                                c.descriptor + "' has " + std::to_string(c.dims) + " dims, the descriptor " +
                                std::to_string(dims));
  return WordCentres{c.words, c.dims, c.centres};
}

// The average-feature channels in fixed point, planar: the texton responses, then the
// fine channels, every value checked against the bound the exactness argument needs.
ChannelPlanes average_feature_values(const features::DescriptorImage& responses, const features::DescriptorImage& fine,
                                     std::int32_t scale) {
  ChannelPlanes planes(responses.width, responses.height, responses.dims + fine.dims);
  const std::size_t n = responses.pixels();
  const auto convert = [&](const features::DescriptorImage& image, int first) {
    for (int d = 0; d < image.dims; ++d) {
      std::int32_t* out = planes.plane(first + d);
      for (std::size_t p = 0; p < n; ++p) {
        const float v = image.data[p * static_cast<std::size_t>(image.dims) + static_cast<std::size_t>(d)];
        if (!(std::fabs(v) <= kTextonResponseBound))
          throw std::runtime_error("average feature " + std::to_string(v) + " (channel " + std::to_string(first + d) +
                                   ") outside the fixed-point bound of " + std::to_string(kTextonResponseBound));
        out[p] = static_cast<std::int32_t>(std::lround(v * static_cast<float>(scale)));
      }
    }
  };
  convert(responses, 0);
  if (fine.dims > 0) convert(fine, responses.dims);
  return planes;
}

IntegralShape bag_shape(int width, int height, int cell, int words) {
  // The integral planes of the cell histograms: a (grid_width x grid_height) "image" at cell size 1.
  return IntegralShape{(width + cell - 1) / cell, (height + cell - 1) / cell, 1, words};
}

}  // namespace

features::DescriptorImage bag_descriptor(Representation bag, const cv::Mat& bgr8, const DescriptorParams& params,
                                         const features::DescriptorImage& texton_responses) {
  switch (bag) {
    case Representation::texton_words: return texton_responses;
    case Representation::sift_words: return features::dense_sift(bgr8, params.sift);
    case Representation::ltp_words: return features::ltp_codes(bgr8, params.ltp);
    case Representation::selfsim_words: return features::self_similarity(bgr8, params.selfsim);
    case Representation::texton_mean: break;
  }
  throw std::invalid_argument("bag_descriptor: texton_mean is not a bag of words");
}

StackConfig stack_config_from(std::vector<codebook::Codebook> codebooks) {
  StackConfig config;
  std::array<bool, kBagsOfWords> found{};
  for (codebook::Codebook& c : codebooks) {
    std::size_t bag = 0;
    while (bag < kBagsOfWords && c.descriptor != kBagDescriptorNames[bag]) ++bag;
    if (bag == kBagsOfWords) throw std::invalid_argument("codebook for unknown descriptor '" + c.descriptor + "'");
    if (found[bag]) throw std::invalid_argument("two codebooks for descriptor '" + c.descriptor + "'");
    found[bag] = true;
    config.codebooks[bag] = std::move(c);
  }
  for (std::size_t bag = 0; bag < kBagsOfWords; ++bag)
    if (!found[bag]) throw std::invalid_argument(std::string("no codebook for descriptor '") + kBagDescriptorNames[bag] + "'");
  return config;
}

std::int32_t texton_fixed_point_scale(std::size_t pixels) {
  const double limit = 2147483648.0 / (static_cast<double>(pixels) * kTextonResponseBound);
  if (limit <= 1.0)
    throw std::invalid_argument("image of " + std::to_string(pixels) +
                                " pixels is too large for exact int32 average-feature integral images");
  std::int32_t scale = 1;
  while (scale < 256 && 2.0 * scale < limit) scale *= 2;
  return scale;
}

RepresentationStack::RepresentationStack(const cv::Mat& bgr8, const StackConfig& config, StackPath path,
                                         const vk::Context* context, std::vector<StageTime>* times,
                                         std::uint64_t binding_limit, StackIntermediates* intermediates)
    : width_(bgr8.cols), height_(bgr8.rows), path_(path), context_(context), cell_(config.cell) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) throw std::invalid_argument("representation stack: needs an 8-bit BGR image");
  if (config.cell < 1) throw std::invalid_argument("representation stack: cell size must be >= 1");
  texton_scale_ = texton_fixed_point_scale(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  if (path == StackPath::device) {
    if (!context) throw std::invalid_argument("representation stack: the device path needs a Vulkan context");
    binding_limit_ = effective_binding_limit(context->info().largest_binding(), binding_limit);
    build_device(bgr8, config, times, intermediates);
  } else {
    build_cpu(bgr8, config, times, intermediates);
  }
}

RepresentationStack RepresentationStack::from_integrals(const RepresentationStack& other) {
  RepresentationStack copy;
  copy.width_ = other.width_;
  copy.height_ = other.height_;
  copy.texton_scale_ = other.texton_scale_;
  copy.cell_ = other.cell_;
  copy.shapes_ = other.shapes_;
  for (int r = 0; r < kRepresentations; ++r)
    copy.host_[static_cast<std::size_t>(r)] = other.integral(static_cast<Representation>(r));
  return copy;
}

RepresentationStack::~RepresentationStack() = default;
RepresentationStack::RepresentationStack(RepresentationStack&&) noexcept = default;
RepresentationStack& RepresentationStack::operator=(RepresentationStack&&) noexcept = default;

void RepresentationStack::build_cpu(const cv::Mat& bgr8, const StackConfig& config, std::vector<StageTime>* times,
                                    StackIntermediates* intermediates) {
  Stopwatch clock(times);
  const features::DescriptorImage texton = features::texton_responses(bgr8, config.descriptors.texton);
  const features::DescriptorImage fine = features::fine_channels(bgr8, config.fine);
  clock.lap("texton");
  const auto mean = static_cast<std::size_t>(Representation::texton_mean);
  ChannelPlanes values = average_feature_values(texton, fine, texton_scale_);
  host_[mean] = integral_image_ref(values, 1);
  shapes_[mean] = host_[mean].shape;
  if (intermediates) intermediates->average_values = std::move(values);
  clock.lap("integral");
  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    const auto r = static_cast<std::size_t>(bag);
    if (!config.computed_bags[r]) {
      shapes_[r] = bag_shape(width_, height_, config.cell, 0);
      host_[r] = IntegralPlanes{shapes_[r], {}};
      continue;
    }
    const codebook::Codebook& vocabulary = config.codebooks[r];
    const features::DescriptorImage descriptors =
        scaled_for(vocabulary, bag_descriptor(static_cast<Representation>(bag), bgr8, config.descriptors, texton));
    if (bag > 0) clock.lap(kBagDescriptorNames[r]);
    const WordCentres centres = centres_of(vocabulary, bag, descriptors.dims);
    const SoftAssignment assignment =
        path_ == StackPath::cpu_fast ? soft_assign_fast(descriptors.data, descriptors.dims, centres, {vocabulary.sigma})
                                     : soft_assign_ref(descriptors.data, descriptors.dims, centres, {vocabulary.sigma});
    clock.lap("assign");
    const ChannelPlanes bins =
        bow_cell_histograms_ref(assignment, width_, height_, config.cell, 0, vocabulary.words);
    host_[r] = integral_image_ref(bins, 1);
    shapes_[r] = host_[r].shape;
    clock.lap("integral");
    if (intermediates) intermediates->assignments[r] = assignment;
  }
}

void RepresentationStack::build_device(const cv::Mat& bgr8, const StackConfig& config, std::vector<StageTime>* times,
                                       StackIntermediates* intermediates) {
  const vk::Context& context = *context_;
  IntegralImageKernel integral(context, binding_limit_);
  SoftAssignKernel assign(context, binding_limit_);
  BowCellsKernel bow(context, binding_limit_);
  const std::size_t pixels = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  vk::CommandStream stream(context, 4 + bow.dispatches_for(pixels));
  const std::uint32_t max_channel_groups = context.info().max_workgroup_count[1];

  Stopwatch clock(times);
  const features::DescriptorImage texton = features::texton_responses(bgr8, config.descriptors.texton);
  const features::DescriptorImage fine = features::fine_channels(bgr8, config.fine);
  clock.lap("texton");

  // Average features: upload each chunk of channels, integrate on the device, keep.
  {
    const auto mean = static_cast<std::size_t>(Representation::texton_mean);
    const ChannelPlanes values = average_feature_values(texton, fine, texton_scale_);
    shapes_[mean] = integral_shape_for(values, 1);
    integral.check_limits(shapes_[mean]);
    const std::size_t in_plane = values.plane_size() * sizeof(std::int32_t);
    const std::size_t out_plane = shapes_[mean].plane_size() * sizeof(std::uint32_t);
    const ChannelChunks chunks =
        plan_channel_chunks(values.channels, in_plane, out_plane, binding_limit_, max_channel_groups, "average features");
    vk::Buffer upload(context, in_plane * static_cast<std::size_t>(chunks.channels_per_chunk), vk::MemoryUse::upload);
    vk::Buffer device_values(context, upload.size(), vk::MemoryUse::device);
    for (int k = 0; k < chunks.count(); ++k) {
      DeviceChunk chunk{static_cast<std::uint32_t>(chunks.first(k)), static_cast<std::uint32_t>(chunks.size(k)), {}};
      const std::size_t in_bytes = in_plane * chunk.count, out_bytes = out_plane * chunk.count;
      std::memcpy(upload.mapped(), values.plane(static_cast<int>(chunk.first)), in_bytes);
      upload.flush(0, in_bytes);
      chunk.sums = vk::Buffer(context, out_bytes, vk::MemoryUse::device);
      IntegralShape shape = shapes_[mean];
      shape.channels = static_cast<int>(chunk.count);
      stream.begin();
      stream.copy(upload, 0, device_values, 0, in_bytes, "upload");
      stream.barrier();
      integral.record(stream, shape, {&device_values, 0, in_bytes}, {&chunk.sums});
      stream.submit_and_wait();
      device_[mean].push_back(std::move(chunk));
    }
    clock.lap("integral");
    if (intermediates) intermediates->average_values = values;
  }

  for (int bag = 0; bag < kBagsOfWords; ++bag) {
    const auto r = static_cast<std::size_t>(bag);
    if (!config.computed_bags[r]) {
      shapes_[r] = bag_shape(width_, height_, config.cell, 0);
      continue;
    }
    const codebook::Codebook& vocabulary = config.codebooks[r];
    const features::DescriptorImage descriptors =
        scaled_for(vocabulary, bag_descriptor(static_cast<Representation>(bag), bgr8, config.descriptors, texton));
    if (bag > 0) clock.lap(kBagDescriptorNames[static_cast<std::size_t>(bag)]);
    const SoftAssignment assignment =
        assign.run(descriptors.data, descriptors.dims, centres_of(vocabulary, bag, descriptors.dims), {vocabulary.sigma});
    clock.lap("assign");

    // Words and weights go up once; each chunk of words is scattered into cleared
    // histograms and integrated into a buffer of its own.
    const std::size_t assignment_bytes = assignment.words.size() * sizeof(std::uint32_t);
    vk::Buffer upload(context, 2 * assignment_bytes, vk::MemoryUse::upload);
    std::memcpy(upload.mapped(), assignment.words.data(), assignment_bytes);
    std::memcpy(static_cast<char*>(upload.mapped()) + assignment_bytes, assignment.weights.data(), assignment_bytes);
    upload.flush(0, 2 * assignment_bytes);
    vk::Buffer words(context, assignment_bytes, vk::MemoryUse::device);
    vk::Buffer weights(context, assignment_bytes, vk::MemoryUse::device);

    shapes_[r] = bag_shape(width_, height_, config.cell, vocabulary.words);
    integral.check_limits(shapes_[r]);
    const std::size_t bins_plane = static_cast<std::size_t>(shapes_[r].image_width) *
                                   static_cast<std::size_t>(shapes_[r].image_height) * sizeof(std::uint32_t);
    const std::size_t sums_plane = shapes_[r].plane_size() * sizeof(std::uint32_t);
    const ChannelChunks chunks = plan_channel_chunks(shapes_[r].channels, bins_plane, sums_plane, binding_limit_,
                                                     max_channel_groups, representation_name(static_cast<Representation>(bag)));
    vk::Buffer bins(context, bins_plane * static_cast<std::size_t>(chunks.channels_per_chunk), vk::MemoryUse::device);
    for (int k = 0; k < chunks.count(); ++k) {
      DeviceChunk chunk{static_cast<std::uint32_t>(chunks.first(k)), static_cast<std::uint32_t>(chunks.size(k)), {}};
      const std::size_t bins_bytes = bins_plane * chunk.count;
      chunk.sums = vk::Buffer(context, sums_plane * chunk.count, vk::MemoryUse::device);
      IntegralShape shape = shapes_[r];
      shape.channels = static_cast<int>(chunk.count);
      stream.begin();
      if (k == 0) {
        stream.copy(upload, 0, words, 0, assignment_bytes, "upload words");
        stream.copy(upload, assignment_bytes, weights, 0, assignment_bytes, "upload weights");
      }
      stream.fill_zero(bins, 0, bins_bytes);
      stream.barrier();
      bow.record(stream, {&words, &weights, width_, height_, config.cell, chunk.first, chunk.count, {&bins, 0, bins_bytes}});
      stream.barrier();
      integral.record(stream, shape, {&bins, 0, bins_bytes}, {&chunk.sums});
      stream.submit_and_wait();
      device_[r].push_back(std::move(chunk));
    }
    clock.lap("integral");
    if (intermediates) intermediates->assignments[r] = assignment;
  }
  box_kernel_ = std::make_unique<BoxSumKernel>(context, binding_limit_);
}

int RepresentationStack::chunk_count(Representation r) const {
  return path_ != StackPath::device ? 1 : static_cast<int>(device_[static_cast<std::size_t>(r)].size());
}

std::vector<BoxSumResult> RepresentationStack::box_sums(std::span<const StackQuery> queries) {
  std::vector<BoxSumResult> results(queries.size());
  // Queries in each representation's own grid coordinates.
  std::vector<BoxQuery> local(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const StackQuery& q = queries[i];
    const auto r = static_cast<std::size_t>(q.representation);
    if (r >= kRepresentations) throw std::out_of_range("box query on an unknown representation");
    if (q.x < 0 || q.y < 0 || q.x >= width_ || q.y >= height_)
      throw std::out_of_range("box query at pixel (" + std::to_string(q.x) + ", " + std::to_string(q.y) +
                              ") outside the " + std::to_string(width_) + "x" + std::to_string(height_) + " image");
    require_channel(q.representation, q.channel, "box query");
    // Bags of words live on the cell grid: the pixel's cell is the rectangle's origin.
    const int cell = q.representation == Representation::texton_mean ? 1 : cell_;
    local[i] = BoxQuery{q.x / cell, q.y / cell, q.rect, q.channel};
  }
  for (std::size_t r = 0; r < kRepresentations; ++r) {
    const int chunks = chunk_count(static_cast<Representation>(r));
    for (int k = 0; k < chunks; ++k) {
      const std::uint32_t first = path_ == StackPath::device ? device_[r][static_cast<std::size_t>(k)].first : 0;
      const std::uint32_t count = path_ == StackPath::device ? device_[r][static_cast<std::size_t>(k)].count
                                                             : static_cast<std::uint32_t>(shapes_[r].channels);
      std::vector<std::size_t> indices;
      for (std::size_t i = 0; i < queries.size(); ++i)
        if (static_cast<std::size_t>(queries[i].representation) == r && local[i].channel >= first &&
            local[i].channel < first + count)
          indices.push_back(i);
      if (indices.empty()) continue;
      if (path_ != StackPath::device) {
        std::vector<BoxQuery> subset;
        for (std::size_t i : indices) subset.push_back(local[i]);
        const std::vector<BoxSumResult> sums = box_sums_ref(host_[r], subset);
        for (std::size_t j = 0; j < indices.size(); ++j) results[indices[j]] = sums[j];
      } else {
        IntegralShape shape = shapes_[r];
        shape.channels = static_cast<int>(count);
        box_kernel_->run_resident(device_[r][static_cast<std::size_t>(k)].sums, shape, first, local, indices, results);
      }
    }
  }
  return results;
}

void RepresentationStack::require_channel(Representation r, std::uint32_t channel, const char* asker) const {
  const int channels = shapes_.at(static_cast<std::size_t>(r)).channels;
  if (channel < static_cast<std::uint32_t>(channels)) return;
  throw std::out_of_range(std::string(asker) + ": channel " + std::to_string(channel) + " of " + representation_name(r) +
                          ", which has " + std::to_string(channels) +
                          (channels == 0 ? " (the stack was configured not to compute it)" : ""));
}

const IntegralPlanes& RepresentationStack::host_integral(Representation r) const {
  if (path_ == StackPath::device) throw std::logic_error("host_integral: the stack lives on the device");
  return host_[static_cast<std::size_t>(r)];
}

std::vector<RepresentationStack::DeviceChunkView> RepresentationStack::device_chunks(Representation r) const {
  if (path_ != StackPath::device) throw std::logic_error("device_chunks: the stack lives on the host");
  std::vector<DeviceChunkView> views;
  for (const DeviceChunk& c : device_[static_cast<std::size_t>(r)]) views.push_back({&c.sums, c.first, c.count});
  return views;
}

IntegralPlanes RepresentationStack::integral(Representation r) const {
  const auto i = static_cast<std::size_t>(r);
  if (path_ != StackPath::device) return host_[i];
  IntegralPlanes out{shapes_[i], std::vector<std::uint32_t>(shapes_[i].total_size())};
  vk::CommandStream stream(*context_, 1);
  for (const DeviceChunk& chunk : device_[i]) {
    vk::Buffer download(*context_, chunk.sums.size(), vk::MemoryUse::download);
    stream.begin();
    stream.copy(chunk.sums, 0, download, 0, chunk.sums.size(), "download");
    stream.barrier();
    stream.submit_and_wait();
    download.invalidate(0, chunk.sums.size());
    std::memcpy(out.sums.data() + out.plane_offset(static_cast<int>(chunk.first)), download.mapped(), chunk.sums.size());
  }
  return out;
}

}  // namespace matchboost
