#pragma once
// The five feature representations of one image that the matching classifier reads
// over rectangles (paper, "Implementation details"): four bags of visual words (texton,
// dense SIFT, local ternary patterns, self-similarity; soft-assigned, accumulated on a
// cell grid) and the average features at full resolution (texton_mean: the 17 raw texton
// responses, then the fine channels a configuration asks for, host/features/
// fine_channels.hpp), each as exact integral images. One object owns them and answers rectangle queries; nobody
// outside knows how they are laid out or split across device buffers.

#include "host/codebook/codebook.hpp"
#include "host/features/dense_sift.hpp"
#include "host/features/fine_channels.hpp"
#include "host/features/ltp.hpp"
#include "host/features/self_similarity.hpp"
#include "host/features/texton.hpp"
#include "host/stack/box_sums.hpp"
#include "host/vk/buffer.hpp"
#include "host/vk/context.hpp"
#include "kernels_ref/box_sums.hpp"
#include "kernels_ref/integral.hpp"
#include "kernels_ref/soft_assign.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace matchboost {

enum class Representation : int { texton_words = 0, sift_words, ltp_words, selfsim_words, texton_mean };
inline constexpr int kBagsOfWords = 4;
inline constexpr int kRepresentations = 5;
const char* representation_name(Representation r);  // "texton_words", ..., "texton_mean"

// The parameters of the four per-pixel descriptors (defaults documented with each).
struct DescriptorParams {
  features::TextonParams texton;
  features::DenseSiftParams sift;
  features::LtpParams ltp;
  features::SelfSimilarityParams selfsim;
};

// Codebook descriptor names, indexed by Representation (texton_words .. selfsim_words).
inline constexpr std::array<const char*, kBagsOfWords> kBagDescriptorNames = {"texton", "sift", "ltp", "selfsim"};

// The descriptor a bag of words clusters, at every pixel of an 8-bit BGR image. The
// texton words cluster the texton responses, which the caller passes in (computed once).
features::DescriptorImage bag_descriptor(Representation bag, const cv::Mat& bgr8, const DescriptorParams& params,
                                         const features::DescriptorImage& texton_responses);

struct StackConfig {
  // One vocabulary per bag of words, indexed by Representation (texton_words ..
  // selfsim_words); each carries its soft-assignment kernel width.
  std::array<codebook::Codebook, kBagsOfWords> codebooks;
  int cell = 4;  // bag-of-words integral images are sub-sampled 4 x 4 in the paper
  DescriptorParams descriptors;
  // Which bags of words the stack computes. One left out costs nothing (no descriptors,
  // soft assignment or integral images: most of a stack's time) and holds no channels,
  // so a query or stump on it is an error; evaluation leaves out those no stump reads.
  std::array<bool, kBagsOfWords> computed_bags{true, true, true, true};
  // Fine channels appended to the average features after the 17 texton responses.
  features::FineChannelParams fine;
};

// A configuration from a codebook file's codebooks, placed by their descriptor names
// (kBagDescriptorNames); throws std::invalid_argument naming a missing or repeated one.
StackConfig stack_config_from(std::vector<codebook::Codebook> codebooks);

// Largest |average feature| the fixed point allows; responses on CIELab stay far inside
// it (Gaussians of Lab within ±128, derivatives and LoG smaller), fine channels too.
inline constexpr float kTextonResponseBound = 256.0f;

// Fixed-point scale of the average features for an image of `pixels` pixels: the largest
// power of two (at most 256) with pixels x kTextonResponseBound x scale < 2^31, so a box
// sum over the whole image is exact in int32. Throws for images above ~8.4 megapixels.
std::int32_t texton_fixed_point_scale(std::size_t pixels);

// A rectangle query at pixel (x, y) of the image. For the bags of words, the rectangle is
// in cells, relative to the cell holding (x, y); for texton_mean, in pixels. channel: a
// word (0 .. words-1) or an average feature (0 .. 16 the texton responses, then the fine
// channels).
struct StackQuery {
  Representation representation = Representation::texton_mean;
  int x = 0;
  int y = 0;
  box::BoxRect rect{};
  std::uint32_t channel = 0;
};

// Time per stage, in the order they ran: "texton", "sift", "ltp", "selfsim" (CPU
// descriptors), "assign" (soft assignment) and "integral" (histograms and prefix sums).
struct StageTime {
  std::string stage;
  double ms = 0.0;
};

// Where a stack is computed and kept: on the host by the reference kernels, on the host
// by the fast CPU kernels (bit-identical: host/stack/soft_assign_fast.hpp), or on the device.
enum class StackPath { cpu_reference, cpu_fast, device };

// Intermediate results a caller may ask to keep (tests check the stack against brute
// force from them; training can reuse them): the soft assignment of each bag of words
// and the fixed-point average-feature planes.
struct StackIntermediates {
  std::array<SoftAssignment, kBagsOfWords> assignments;
  ChannelPlanes average_values;
};

class RepresentationStack {
 public:
  // Computes every representation of an 8-bit BGR image. The device path needs a
  // context; its integral images stay on the device, split across buffers that fit the
  // device's binding limit (binding_limit > 0 lowers it, for tests).
  RepresentationStack(const cv::Mat& bgr8, const StackConfig& config, StackPath path,
                      const vk::Context* context = nullptr, std::vector<StageTime>* times = nullptr,
                      std::uint64_t binding_limit = 0, StackIntermediates* intermediates = nullptr);
  // A CPU-path stack holding another stack's integral images (downloaded if it lives on
  // the device): the reference evaluated on exactly the device's representations.
  static RepresentationStack from_integrals(const RepresentationStack& other);

  ~RepresentationStack();
  RepresentationStack(RepresentationStack&&) noexcept;
  RepresentationStack& operator=(RepresentationStack&&) noexcept;

  int width() const { return width_; }
  int height() const { return height_; }
  StackPath path() const { return path_; }
  std::int32_t texton_scale() const { return texton_scale_; }
  int cell() const { return cell_; }  // bag-of-words cell size in pixels
  // Shape of a representation's integral planes (the cell grid for bags of words).
  const IntegralShape& shape(Representation r) const { return shapes_[static_cast<std::size_t>(r)]; }
  // How many device buffers hold a representation (1 on the CPU path).
  int chunk_count(Representation r) const;

  // Box sums and areas (in the representation's units: cells or pixels), clipped to the
  // grid. Throws std::out_of_range for a channel or pixel outside the representation.
  std::vector<BoxSumResult> box_sums(std::span<const StackQuery> queries);
  // Throws std::out_of_range, naming `asker`, unless representation r holds `channel`
  // (a bag of words left out by StackConfig::computed_bags holds none).
  void require_channel(Representation r, std::uint32_t channel, const char* asker) const;

  // A representation's integral planes on the host (a download on the device path).
  IntegralPlanes integral(Representation r) const;

  // For kernels that read the integral images in place (the cost volume). CPU path:
  // the planes themselves. Device path: the buffers, each holding the integral planes
  // of channels [first, first + count).
  const IntegralPlanes& host_integral(Representation r) const;
  struct DeviceChunkView {
    const vk::Buffer* sums = nullptr;
    std::uint32_t first = 0;
    std::uint32_t count = 0;
  };
  std::vector<DeviceChunkView> device_chunks(Representation r) const;

 private:
  struct DeviceChunk;
  RepresentationStack() = default;
  void build_cpu(const cv::Mat& bgr8, const StackConfig& config, std::vector<StageTime>* times,
                 StackIntermediates* intermediates);
  void build_device(const cv::Mat& bgr8, const StackConfig& config, std::vector<StageTime>* times,
                    StackIntermediates* intermediates);

  int width_ = 0, height_ = 0;
  StackPath path_ = StackPath::cpu_reference;
  const vk::Context* context_ = nullptr;
  std::uint64_t binding_limit_ = 0;
  std::int32_t texton_scale_ = 1;
  int cell_ = 4;  // bag-of-words cell size
  std::array<IntegralShape, kRepresentations> shapes_{};
  std::array<IntegralPlanes, kRepresentations> host_;                     // CPU path
  std::array<std::vector<DeviceChunk>, kRepresentations> device_;         // device path
  std::unique_ptr<BoxSumKernel> box_kernel_;
};

}  // namespace matchboost
