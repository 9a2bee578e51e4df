// The texton filter bank on inputs whose responses are known analytically, against
// OpenCV's own Gaussian blur, and on bad input.

#include "host/features/texton.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <latch>
#include <string>
#include <stdexcept>
#include <thread>
#include <vector>

namespace matchboost::features {
namespace {

// Output dimensions, as documented in texton.hpp.
constexpr int kLoGFirst = 9;
constexpr int kDx2 = 13, kDy2 = 14, kDx4 = 15, kDy4 = 16;

// Each response is a float sum over two passes of at most 49 taps (σ = 8, radius 24) of
// values of magnitude at most 100 (L); each float operation rounds by at most 2^-24
// relative, so the error is below 2 · 49 · 2^-24 · 100 ≈ 6e-4 (and OpenCV's float Lab
// conversion may differ by a few ulps between its vector and scalar paths).
constexpr float kRoundingTolerance = 1e-3f;

cv::Vec3f lab_of(const cv::Vec3b& bgr) {
  cv::Mat pixel(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), unit, lab;
  pixel.convertTo(unit, CV_32F, 1.0 / 255.0);
  cv::cvtColor(unit, lab, cv::COLOR_BGR2Lab);
  return lab.at<cv::Vec3f>(0, 0);
}

TEST(Texton, OutputShape) {
  const DescriptorImage d = texton_responses(cv::Mat(23, 37, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_EQ(d.width, 37);
  EXPECT_EQ(d.height, 23);
  EXPECT_EQ(d.dims, kTextonDims);
  EXPECT_EQ(d.data.size(), 37u * 23u * 17u);
}

// Threads whose texton responses are this process's first Lab conversions (CTest runs
// each test in its own process), released at once, as batch preparation threads are:
// each gets the single-threaded result. Under the sanitizer build LeakSanitizer also
// checks that OpenCV's lazily built Lab tables were built once (see
// build_opencv_lab_tables_once in texton.cpp).
TEST(Texton, ConcurrentFirstCallsAgreeWithASerialCall) {
  cv::Mat image(19, 29, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  constexpr int kThreads = 4;
  std::vector<DescriptorImage> results(kThreads);
  std::latch start(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      start.arrive_and_wait();
      results[static_cast<std::size_t>(t)] = texton_responses(image);
    });
  for (std::thread& t : threads) t.join();
  const DescriptorImage serial = texton_responses(image);
  for (const DescriptorImage& r : results) EXPECT_EQ(r.data, serial.data);
}

// A constant image: every Gaussian equals the constant's Lab value, every derivative and
// LoG is zero, at every pixel including the borders (BORDER_REFLECT keeps it constant).
TEST(Texton, ConstantImageGivesItsLabValueAndZeroDerivatives) {
  const cv::Vec3b colour(40, 120, 200);
  const cv::Vec3f lab = lab_of(colour);
  const DescriptorImage d = texton_responses(cv::Mat(29, 41, CV_8UC3, cv::Scalar(colour[0], colour[1], colour[2])));
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      const float* v = d.at(x, y);
      for (int scale = 0; scale < 3; ++scale)
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(v[scale * 3 + c], lab[c], kRoundingTolerance) << "Gaussian " << scale << " channel " << c
                                                                     << " at " << x << "," << y;
      for (int k = kLoGFirst; k < kTextonDims; ++k)
        ASSERT_NEAR(v[k], 0.0f, kRoundingTolerance) << kTextonResponseNames[static_cast<std::size_t>(k)] << " at " << x
                                                     << "," << y;
    }
}

// A vertical step edge from dark (columns < edge) to bright: the x-derivative is positive,
// peaks on the two columns either side of the edge with equal values (the kernel is
// antisymmetric about the edge), and sums along the row to exactly the step height h (the
// discrete ∫ f' dx = h: Σ_x Σ_k f(x+k) w(k) = h Σ_k k w(k) = h, since the kernel gives the
// exact slope on a ramp); the y-derivative is zero.
// The LoG changes sign across the edge: positive on the dark side, negative on the bright.
TEST(Texton, VerticalStepEdge) {
  const int width = 64, height = 24, edge = 30;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(50, 50, 50));
  image.colRange(edge, width).setTo(cv::Scalar(200, 200, 200));
  const float step = lab_of({200, 200, 200})[0] - lab_of({50, 50, 50})[0];
  const DescriptorImage d = texton_responses(image);

  const struct {
    int dx, dy;
    float sigma;
  } derivatives[] = {{kDx2, kDy2, 2.0f}, {kDx4, kDy4, 4.0f}};
  for (const auto& der : derivatives) {
    for (int y = 0; y < height; ++y) {
      int argmax = 0;
      double row_sum = 0.0;
      for (int x = 0; x < width; ++x) {
        const float gx = d.at(x, y)[der.dx];
        row_sum += gx;
        ASSERT_GE(gx, -kRoundingTolerance) << "x-derivative against the edge's direction at " << x << "," << y;
        if (gx > d.at(argmax, y)[der.dx]) argmax = x;
        ASSERT_NEAR(d.at(x, y)[der.dy], 0.0f, kRoundingTolerance) << "y-derivative at " << x << "," << y;
      }
      EXPECT_TRUE(argmax == edge - 1 || argmax == edge) << "peak at column " << argmax << ", row " << y;
      EXPECT_NEAR(d.at(edge - 1, y)[der.dx], d.at(edge, y)[der.dx], kRoundingTolerance);
      // 64 values, each within the rounding tolerance.
      EXPECT_NEAR(row_sum, step, static_cast<float>(width) * kRoundingTolerance)
          << "sigma " << der.sigma << ", row " << y;
    }
  }
  for (int k = kLoGFirst; k < kLoGFirst + 4; ++k) {
    EXPECT_GT(d.at(edge - 1, height / 2)[k], 0.0f) << kTextonResponseNames[static_cast<std::size_t>(k)];
    EXPECT_LT(d.at(edge, height / 2)[k], 0.0f) << kTextonResponseNames[static_cast<std::size_t>(k)];
    EXPECT_NEAR(d.at(edge - 1, height / 2)[k], -d.at(edge, height / 2)[k], kRoundingTolerance);
  }
}

// The Gaussians equal OpenCV's GaussianBlur of the whole Lab image (same 3σ radius and
// border): the strips filtered in parallel leave no seams, and L, a, b are in order.
TEST(Texton, GaussiansMatchWholeImageGaussianBlur) {
  cv::Mat image(61, 97, CV_8UC3);  // more rows than strips, so there are seams to check
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::Mat unit, lab;
  image.convertTo(unit, CV_32F, 1.0 / 255.0);
  cv::cvtColor(unit, lab, cv::COLOR_BGR2Lab);
  const DescriptorImage d = texton_responses(image);
  const int radii[] = {3, 6, 12};
  const double sigmas[] = {1.0, 2.0, 4.0};
  for (int scale = 0; scale < 3; ++scale) {
    cv::Mat blurred;
    const int size = 2 * radii[scale] + 1;
    cv::GaussianBlur(lab, blurred, cv::Size(size, size), sigmas[scale], sigmas[scale], cv::BORDER_REFLECT);
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x)
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(d.at(x, y)[scale * 3 + c], blurred.at<cv::Vec3f>(y, x)[c], kRoundingTolerance)
              << "scale " << scale << " channel " << c << " at " << x << "," << y;
  }
}

// Works on images smaller than the largest kernel (reflection repeats) without crashing.
TEST(Texton, TinyImagesGiveFiniteResponses) {
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(5, 1), cv::Size(1, 5), cv::Size(3, 2)}) {
    cv::Mat image(size, CV_8UC3);
    cv::RNG rng(3);
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
    const DescriptorImage d = texton_responses(image);
    ASSERT_EQ(d.width, size.width);
    for (float v : d.data) ASSERT_TRUE(std::isfinite(v));
  }
}

// The exactness the header documents, on the kernels texton_responses builds, applied
// the way it applies them (cv::sepFilter2D, correlation): on L = a·x the x-derivative is
// a, and on L = (x - c)²/2 (x²/2 moved to the image centre: the LoG is translation
// invariant, and the smaller values keep float rounding down) the LoG is 1, at every
// pixel the border does not reach. Tolerances: each output is a float sum of at most
// 2 · 49 products with inputs up to |L| ≈ 40 (ramp) or 600 (quadratic) and kernel taps
// rounded to float (2^-24 relative); the sums that cancel exactly in double then leave
// errors of order taps · 2^-24 · |L| · max|w|: measured at most 3.5e-7 (ramp) and 6e-7
// (LoG) over these σ, so 1e-5 leaves a wide margin and still catches any real error.
TEST(Texton, KernelsAreExactOnRampsAndQuadratics) {
  constexpr float kSlope = 0.7f;
  for (const float sigma : {kTextonMinSigma, 1.0f, 2.0f, 4.0f, 8.0f}) {
    const TextonKernels k = texton_kernels(sigma, 3.0f);
    const int radius = k.gauss.rows / 2;
    const int size = 2 * radius + 1 + 16;  // 16 interior pixels per row and column
    cv::Mat ramp_x(size, size, CV_32F), ramp_y(size, size, CV_32F), quadratic(size, size, CV_32F);
    const float c = static_cast<float>(size / 2);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        ramp_x.at<float>(y, x) = kSlope * static_cast<float>(x);
        ramp_y.at<float>(y, x) = kSlope * static_cast<float>(y);
        quadratic.at<float>(y, x) = 0.5f * (static_cast<float>(x) - c) * (static_cast<float>(x) - c);
      }
    const cv::Point anchor(-1, -1);
    cv::Mat dx, dy, lxx, lyy;
    cv::sepFilter2D(ramp_x, dx, CV_32F, k.first, k.gauss, anchor, 0.0, cv::BORDER_REFLECT);
    cv::sepFilter2D(ramp_y, dy, CV_32F, k.gauss, k.first, anchor, 0.0, cv::BORDER_REFLECT);
    cv::sepFilter2D(quadratic, lxx, CV_32F, k.second, k.gauss, anchor, 0.0, cv::BORDER_REFLECT);
    cv::sepFilter2D(quadratic, lyy, CV_32F, k.gauss, k.second, anchor, 0.0, cv::BORDER_REFLECT);
    for (int y = radius; y < size - radius; ++y)
      for (int x = radius; x < size - radius; ++x) {
        ASSERT_NEAR(dx.at<float>(y, x), kSlope, 1e-5f) << "sigma " << sigma << " at " << x << "," << y;
        ASSERT_NEAR(dy.at<float>(y, x), kSlope, 1e-5f) << "sigma " << sigma << " at " << x << "," << y;
        ASSERT_NEAR(lxx.at<float>(y, x) + lyy.at<float>(y, x), 1.0f, 1e-5f) << "sigma " << sigma << " at " << x << ","
                                                                             << y;
      }
  }
}

// texton_responses applies exactly those kernels to the Lab L channel (here the LoG at
// σ = 2 and the x-derivative at σ = 4, against whole-image filtering).
TEST(Texton, ResponsesUseTheExposedKernels) {
  cv::Mat image(45, 70, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::Mat unit, lab, l;
  image.convertTo(unit, CV_32F, 1.0 / 255.0);
  cv::cvtColor(unit, lab, cv::COLOR_BGR2Lab);
  cv::extractChannel(lab, l, 0);
  const TextonKernels log2 = texton_kernels(2.0f, 3.0f), deriv4 = texton_kernels(4.0f, 3.0f);
  cv::Mat lxx, lyy, dx;
  cv::sepFilter2D(l, lxx, CV_32F, log2.second, log2.gauss, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
  cv::sepFilter2D(l, lyy, CV_32F, log2.gauss, log2.second, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
  cv::sepFilter2D(l, dx, CV_32F, deriv4.first, deriv4.gauss, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
  const DescriptorImage d = texton_responses(image);
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      ASSERT_NEAR(d.at(x, y)[kLoGFirst + 1], lxx.at<float>(y, x) + lyy.at<float>(y, x), kRoundingTolerance)
          << x << "," << y;
      ASSERT_NEAR(d.at(x, y)[kDx4], dx.at<float>(y, x), kRoundingTolerance) << x << "," << y;
    }
}

// A σ so small that the sampled Gaussian's off-centre taps underflow (0.02 px) used to
// give all-NaN output; it, and anything below kTextonMinSigma, is now rejected with a
// message naming the σ. kTextonMinSigma itself works and is finite.
TEST(Texton, RejectsSigmaBelowTheMinimum) {
  const cv::Mat ok(12, 12, CV_8UC3, cv::Scalar(10, 80, 160));
  TextonParams tiny;
  tiny.log_sigmas[0] = 0.02f;
  try {
    texton_responses(ok, tiny);
    ADD_FAILURE() << "sigma 0.02 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.02"), std::string::npos) << e.what();
  }
  TextonParams just_below;
  just_below.derivative_sigmas[1] = 0.29f;
  EXPECT_THROW(texton_responses(ok, just_below), std::invalid_argument);
  EXPECT_THROW(texton_kernels(0.02f, 3.0f), std::invalid_argument);
  TextonParams minimum;
  minimum.gaussian_sigmas[0] = minimum.log_sigmas[0] = minimum.derivative_sigmas[0] = kTextonMinSigma;
  const DescriptorImage d = texton_responses(ok, minimum);
  for (float v : d.data) ASSERT_TRUE(std::isfinite(v));
}

TEST(Texton, RejectsBadInput) {
  EXPECT_THROW(texton_responses(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(texton_responses(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(texton_responses(cv::Mat(8, 8, CV_32FC3, cv::Scalar(0, 0, 0))), std::invalid_argument);
  EXPECT_THROW(texton_responses(cv::Mat(8, 8, CV_8UC4, cv::Scalar(0, 0, 0, 0))), std::invalid_argument);
  const cv::Mat ok(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  TextonParams zero_sigma;
  zero_sigma.log_sigmas[2] = 0.0f;
  EXPECT_THROW(texton_responses(ok, zero_sigma), std::invalid_argument);
  TextonParams constant_border;
  constant_border.border_type = cv::BORDER_CONSTANT;
  EXPECT_THROW(texton_responses(ok, constant_border), std::invalid_argument);
  try {
    texton_responses(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CV_8UC3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace matchboost::features
