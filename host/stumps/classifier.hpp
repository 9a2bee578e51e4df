#pragma once
// From a trained (or random) model to what the kernels evaluate: the stack
// configuration (its vocabularies) and the stumps with thresholds in integral units.

#include "host/model/model.hpp"
#include "host/stack/representation_stack.hpp"
#include "host/stumps/cost_volume.hpp"

namespace matchboost {

// The representation stack a model reads: its codebooks and cell size, default descriptors.
StackConfig stack_config_for(const model::Model& model);
// The same, computing only the bags of words the model's stumps read: all that
// evaluating it needs (a model without bag-of-words stumps skips most of a stack's work).
StackConfig stack_config_to_evaluate(const model::Model& model);

// The model's stumps for `image`'s stack: rectangles inlined, theta converted to the
// integral images' units (bags of words: times kWeightOne, a pixel's total soft weight;
// average features: times the stack's fixed-point scale), one correctly rounded float
// multiplication computed once here and shared by the device and the reference.
StumpsByRepresentation stumps_for(const model::Model& model, const RepresentationStack& image);

}  // namespace matchboost
