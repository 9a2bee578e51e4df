// Constants of the CRF's moment-matched planar messages, shared by the C++ reference
// (kernels_ref/mean_field.cpp) and shaders/crf/crf_messages.comp: plain macros, valid in
// both languages.

// Standard deviations of the Gaussian label compatibility kept; the dropped tails are
// below exp(-12.5) < 4e-6 of a source label's mass.
#define MB_CRF_TRUNCATION 5.0
// A source label whose kernel-weighted mass a_i(l') is at most this sends no message.
#define MB_CRF_NEGLIGIBLE_MASS 1e-12
