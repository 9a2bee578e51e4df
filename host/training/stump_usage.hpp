#pragma once
// What boosting picked: the stumps of a model counted per block of rounds by the kind of
// evidence they read (representation, channel family, rectangle size), so that a recipe's
// effect on the model can be read from the model itself.
#include "host/model/model.hpp"

#include <string>

namespace matchboost::training {

// The channel family a stump reads: "words" (a bag of words), "texton" (the 17 texton
// responses), "lab" or "census" (the fine channels).
std::string channel_family(const model::Model& model, const model::Stump& stump);

// CSV with header first_round,last_round,representation,family,size,stumps: for every
// block of `block` rounds (1-based, the last one may be shorter) and every combination
// present in it, how many stumps read it. size is the octave of the rectangle's longer
// side in its own units (pixels for the average features, cells for the bags of
// words): "1", "2-3", "4-7", "8-15", "16+". std::invalid_argument for block < 1.
std::string stump_usage_csv(const model::Model& model, int block = 100);

}  // namespace matchboost::training
