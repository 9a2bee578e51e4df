#include "host/stack/soft_assign.hpp"

#include "host/stack/channel_chunks.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace matchboost {

namespace {

struct Push {
  std::uint32_t pixels;
  std::int32_t words;
  float sigma;
};
constexpr std::uint32_t kGroupSize = 64;  // local_size_x of soft_assign.comp

// Rows of `dims` floats copied into rows of `padded` floats, the rest zero.
void copy_padded(const float* src, std::size_t rows, int dims, int padded, float* dst) {
  for (std::size_t r = 0; r < rows; ++r) {
    std::memcpy(dst + r * static_cast<std::size_t>(padded), src + r * static_cast<std::size_t>(dims),
                static_cast<std::size_t>(dims) * sizeof(float));
    std::fill(dst + r * static_cast<std::size_t>(padded) + dims, dst + (r + 1) * static_cast<std::size_t>(padded), 0.0f);
  }
}

}  // namespace

SoftAssignKernel::SoftAssignKernel(const vk::Context& context, std::uint64_t binding_limit)
    : context_(context),
      binding_limit_(effective_binding_limit(context.info().largest_binding(), binding_limit)),
      stream_(context, 4) {}

const vk::ComputePipeline& SoftAssignKernel::pipeline(int vec4s) {
  auto it = pipelines_.find(vec4s);
  if (it == pipelines_.end())
    it = pipelines_
             .emplace(vec4s, vk::ComputePipeline(context_, {"soft_assign", 4, sizeof(Push), {static_cast<std::uint32_t>(vec4s)},
                                                            {vk::ReadOnlyBinding::texels(0, VK_FORMAT_R32G32B32A32_SFLOAT),
                                                             vk::ReadOnlyBinding::texels(1, VK_FORMAT_R32G32B32A32_SFLOAT)}}))
             .first;
  return it->second;
}

SoftAssignment SoftAssignKernel::run(std::span<const float> descriptors, int dims, const WordCentres& codebook,
                                     const SoftAssignParams& params, double* kernel_ms) {
  check_soft_assign_inputs(descriptors, dims, codebook, params);
  SoftAssignment out;
  out.pixels = descriptors.size() / static_cast<std::size_t>(dims);
  out.words.resize(out.pixels * kNearestWords);
  out.weights.resize(out.pixels * kNearestWords);
  if (kernel_ms) *kernel_ms = 0.0;
  if (out.pixels == 0) return out;

  const int vec4s = (dims + 3) / 4, padded = 4 * vec4s;
  // Worst case per word: the distance loop, the 7-step insertion and the loop itself.
  const std::uint64_t loop_iterations = static_cast<std::uint64_t>(codebook.words) * static_cast<std::uint64_t>(vec4s + kNearestWords) + 4 * kNearestWords;
  const std::uint32_t loop_budget = context_.info().max_shader_loop_iterations;
  if (loop_budget != 0 && loop_iterations > loop_budget)
    throw std::runtime_error("soft assignment: " + std::to_string(codebook.words) + " words of " + std::to_string(dims) +
                             " dims need ~" + std::to_string(loop_iterations) + " loop iterations per pixel, above " +
                             context_.info().name + "'s limit of " + std::to_string(loop_budget));
  const std::size_t centre_bytes = static_cast<std::size_t>(codebook.words) * static_cast<std::size_t>(padded) * sizeof(float);
  if (centre_bytes > binding_limit_)
    throw std::runtime_error("soft assignment: the codebook (" + std::to_string(centre_bytes) +
                             " bytes) exceeds the device's largest storage binding");
  const std::size_t descriptor_bytes = static_cast<std::size_t>(padded) * sizeof(float);
  const std::size_t result_bytes = kNearestWords * sizeof(std::uint32_t);
  // Pixels per pass: every binding within the limit, and workgroups within the x limit.
  const std::size_t per_pass = std::min<std::size_t>(
      {binding_limit_ / std::max(descriptor_bytes, result_bytes),
       std::size_t{context_.info().max_workgroup_count[0]} * kGroupSize, out.pixels});

  vk::Buffer centres_upload(context_, centre_bytes, vk::MemoryUse::upload);
  copy_padded(codebook.centres.data(), static_cast<std::size_t>(codebook.words), dims, padded,
              static_cast<float*>(centres_upload.mapped()));
  centres_upload.flush(0, centre_bytes);
  vk::Buffer centres(context_, centre_bytes, vk::MemoryUse::device);
  vk::Buffer input_upload(context_, per_pass * descriptor_bytes, vk::MemoryUse::upload);
  vk::Buffer input(context_, per_pass * descriptor_bytes, vk::MemoryUse::device);
  vk::Buffer words(context_, per_pass * result_bytes, vk::MemoryUse::device);
  vk::Buffer weights(context_, per_pass * result_bytes, vk::MemoryUse::device);
  vk::Buffer words_download(context_, per_pass * result_bytes, vk::MemoryUse::download);
  vk::Buffer weights_download(context_, per_pass * result_bytes, vk::MemoryUse::download);
  const vk::ComputePipeline& kernel = pipeline(vec4s);

  for (std::size_t first = 0; first < out.pixels; first += per_pass) {
    const std::size_t n = std::min(per_pass, out.pixels - first);
    const std::size_t in_bytes = n * descriptor_bytes, res_bytes = n * result_bytes;
    copy_padded(descriptors.data() + first * static_cast<std::size_t>(dims), n, dims, padded,
                static_cast<float*>(input_upload.mapped()));
    input_upload.flush(0, in_bytes);

    const Push push{static_cast<std::uint32_t>(n), codebook.words, params.sigma};
    const std::array<vk::BufferRange, 4> bindings{
        {{&input, 0, in_bytes}, {&centres}, {&words, 0, res_bytes}, {&weights, 0, res_bytes}}};
    stream_.begin();
    if (first == 0) stream_.copy(centres_upload, 0, centres, 0, centre_bytes, "upload codebook");
    stream_.copy(input_upload, 0, input, 0, in_bytes, "upload descriptors");
    stream_.barrier();
    stream_.dispatch(kernel, bindings, &push, sizeof push,
                     {static_cast<std::uint32_t>((n + kGroupSize - 1) / kGroupSize), 1, 1}, "soft_assign");
    stream_.barrier();
    stream_.copy(words, 0, words_download, 0, res_bytes, "download words");
    stream_.copy(weights, 0, weights_download, 0, res_bytes, "download weights");
    stream_.barrier();
    stream_.submit_and_wait();
    words_download.invalidate(0, res_bytes);
    weights_download.invalidate(0, res_bytes);
    std::memcpy(out.words.data() + first * kNearestWords, words_download.mapped(), res_bytes);
    std::memcpy(out.weights.data() + first * kNearestWords, weights_download.mapped(), res_bytes);
    if (kernel_ms)
      for (const vk::KernelTime& t : stream_.times())
        if (t.label == "soft_assign") *kernel_ms += t.ms;
  }
  return out;
}

}  // namespace matchboost
