#pragma once
// The 17-D texton filter bank of Winn, Criminisi & Minka (ICCV 2005), as used by
// Shotton's TextonBoost and Ladický's ALE, and by the paper both clustered into textons
// and averaged directly ("17 dimensional non-clustered texton features"), computed at
// every pixel on CIELab.
//
// Output order (data index d of each pixel's descriptor), with the default sigmas:
//   d  0.. 2  Gaussian σ=1 on L, a, b          d  9..12  Laplacian of Gaussian σ=1, 2, 4, 8 on L
//   d  3.. 5  Gaussian σ=2 on L, a, b          d 13, 14  d/dx, d/dy of Gaussian σ=2 on L
//   d  6.. 8  Gaussian σ=4 on L, a, b          d 15, 16  d/dx, d/dy of Gaussian σ=4 on L
//
// Units: Lab as OpenCV's float conversion gives it (L in [0, 100], a and b roughly in
// [-127, 127]). Gaussians are weighted averages, so in Lab units. The derivatives are
// those of the Gaussian-smoothed L, in L units per pixel, with x to the right and y
// DOWN the image (image rows): d/dy > 0 where L grows towards the bottom. The LoG is
// d²/dx² + d²/dy² of the smoothed L, in L units per pixel². Responses are not
// σ-normalised (no σ or σ² factor), as in the original bank. The discrete kernels are
// normalised so that these units are exact: Gaussians sum to 1, first-derivative kernels
// sum to 0 and give exactly the slope on a linear ramp, second-derivative kernels sum to 0
// and give exactly 1 on x²/2.

#include "host/features/descriptor_image.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <string_view>

namespace matchboost::features {

inline constexpr int kTextonDims = 17;

// Short names of the 17 responses in output order (σ as for the default parameters).
inline constexpr std::array<std::string_view, kTextonDims> kTextonResponseNames = {
    "L_gauss1", "a_gauss1", "b_gauss1", "L_gauss2", "a_gauss2", "b_gauss2", "L_gauss4", "a_gauss4", "b_gauss4",
    "L_log1",   "L_log2",   "L_log4",   "L_log8",   "L_dx2",    "L_dy2",    "L_dx4",    "L_dy4"};

// Smallest accepted σ (px). The ±1 taps of a sampled Gaussian are exp(-1/(2σ²)) of its
// centre tap, and the LoG kernel's centre is what remains of -1 after its DC term is
// removed, a difference that cancels to nothing as those taps vanish: computed in double,
// the second-derivative kernel sums to 4e-15 at σ = 0.3, 2e-12 at 0.2, 1e-3 at 0.12 and is
// [1, 0, 1] (sum 2, so a constant image gets a LoG of twice its L) at 0.1; below ~0.026
// the taps underflow to 0 and the normalisation is 0/0, which filled every response with
// NaN. Nothing that small is resolved by the pixel grid anyway (the bank starts at 1 px).
inline constexpr float kTextonMinSigma = 0.3f;

struct TextonParams {
  // Scales (px) of the Winn/Criminisi/Minka bank: Gaussians on L, a, b; LoG on L;
  // x- and y-derivatives of Gaussians on L. Changing them keeps 17 dims and their order.
  std::array<float, 3> gaussian_sigmas = {1.0f, 2.0f, 4.0f};
  std::array<float, 4> log_sigmas = {1.0f, 2.0f, 4.0f, 8.0f};
  std::array<float, 2> derivative_sigmas = {2.0f, 4.0f};
  // Kernels are truncated at radius ceil(radius_in_sigmas × σ) px: 3σ keeps 99.7% of a
  // Gaussian's mass (radius 24 px, 49 taps, for the σ=8 LoG).
  float radius_in_sigmas = 3.0f;
  // How the image is extended past its edges: cv::BORDER_REFLECT (fedcba|abcdef), so a
  // constant image stays constant and an edge at the border is not invented. Also
  // accepted: cv::BORDER_REFLECT_101, cv::BORDER_REPLICATE.
  int border_type = cv::BORDER_REFLECT;
};

// The 1-D kernels of one σ, as texton_responses applies them with cv::sepFilter2D: as
// correlations, response(x) = Σ_k f(x + k) w(k), k in [-radius, radius] with radius =
// max(1, ceil(radius_in_sigmas · σ)). Built in double, stored as CV_32F column vectors.
// Exposed so that their exactness can be tested directly (texton_test.cpp).
struct TextonKernels {
  cv::Mat gauss;   // sums to 1
  cv::Mat first;   // d/dx: sums to 0, Σ k w(k) = 1, so a ramp a·x gives exactly a
  cv::Mat second;  // d²/dx²: sums to 0, Σ k² w(k) = 2, so x²/2 gives exactly 1
};

// Throws std::invalid_argument for σ not finite or below kTextonMinSigma, radius_in_sigmas
// not finite and > 0, or (as a last check) a kernel whose normalising sum or moment is
// not finite and non-zero; the message names σ.
TextonKernels texton_kernels(float sigma, float radius_in_sigmas);

// The image in CIELab as the bank reads it: CV_32FC3, OpenCV's float conversion of the
// BGR values scaled to [0, 1] (safe to call from several threads at once).
cv::Mat cielab(const cv::Mat& bgr8);

// The 17 filter responses at every pixel of an 8-bit BGR image (CV_8UC3, non-empty), in
// the order and units above. Throws std::invalid_argument on another input type, on a
// sigma that is not finite or is below kTextonMinSigma (the message names it), a
// radius_in_sigmas not > 0, or an unsupported border type. Rows are filtered in
// parallel strips (matchboost::parallel_for).
DescriptorImage texton_responses(const cv::Mat& bgr8, const TextonParams& params = {});

}  // namespace matchboost::features
