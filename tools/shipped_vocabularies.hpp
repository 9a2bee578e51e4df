#pragma once
// The vocabularies that ship with matchboost (assets/), as `bench` and `verify` read them.

#include "host/stack/representation_stack.hpp"

#include <string>

namespace matchboost::tools {

inline constexpr const char* kShippedCodebookFile = MATCHBOOST_ASSET_DIR "/codebooks-middlebury2006.mbcb";

// The vocabularies in `path`, cut to their first `words` words when words > 0 (kernel
// widths unchanged): fewer words make a software-Vulkan run take seconds, not minutes.
// UsageError naming `command` when a codebook has fewer words.
StackConfig vocabularies_cut_to(const std::string& path, int words, const std::string& command);

}  // namespace matchboost::tools
