#pragma once
// The fully connected CRF over a change map: two labels, unchanged and changed, the
// kernels on the second image's colours, as the paper's framework implies for its
// TimeLapse task. The unary is the classifier's own: boosting's response H approximates
// half the log-odds of a match, so P(change) = 1 / (1 + exp(2H)) and the label energies
// -log P(unchanged), -log P(changed) (probabilities clamped to [1e-6, 1 - 1e-6]). The
// compatibility is the CRF's Gaussian of the label distance at a width that makes it
// all but Potts' (μ(unchanged, changed) = exp(-1 / 2σ²), 0.004 at σ 0.3).
#include "host/vk/context.hpp"
#include "kernels_ref/mean_field.hpp"

#include <opencv2/core.hpp>

namespace matchboost {

// The change CRF's parameters by default: CrfParams' kernel widths, σ_pln 0.3, and the
// weight chosen on the change training sets (docs/models.md).
CrfParams change_crf_defaults();

struct ChangeCrfResult {
  MeanFieldResult mean_field;  // marginals (pixels x 2: unchanged, changed)
  cv::Mat change;              // CV_32FC1: the marginal of "changed"
};

// `change_probability`: CV_32FC1, the classifier's P(change) per pixel of `after_bgr`
// (CV_8UC3, the second image). On `device`, or the CPU reference when it is null.
// std::invalid_argument for types or sizes that disagree, or planarity on.
ChangeCrfResult regularise_change(const cv::Mat& change_probability, const cv::Mat& after_bgr, const CrfParams& params,
                                  const vk::Context* device = nullptr);

}  // namespace matchboost
