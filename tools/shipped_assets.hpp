#pragma once
// The files that ship with matchboost (vocabularies, models, the demo pair), as the tools
// find them: in a bundle (scripts/bundle.sh), share/matchboost/ beside bin/; in a build
// tree, the source tree's assets/ and, for the demo pair, Debian's opencv-doc.

#include "host/stack/representation_stack.hpp"

#include <string>

namespace matchboost::tools {

// `<program's folder>/../share/matchboost/<name>` when that file exists, else
// `<source tree>/assets/<name>`. Found the same from any working directory.
std::string shipped_asset(const std::string& name);

inline std::string shipped_codebook_file() { return shipped_asset("codebooks-middlebury2006.mbcb"); }

// The full-size Middlebury Aloe pair and its ground truth ("aloeL.jpg", "aloeR.jpg",
// "aloeGT.png"): `<program's folder>/../share/matchboost/demo/<name>` in a bundle, else
// Debian's /usr/share/doc/opencv-doc/examples/data/<name>.
std::string demo_image(const std::string& name);

// The vocabularies in `path`, cut to their first `words` words when words > 0 (kernel
// widths unchanged): fewer words make a software-Vulkan run take seconds, not minutes.
// UsageError naming `command` when a codebook has fewer words.
StackConfig vocabularies_cut_to(const std::string& path, int words, const std::string& command);

}  // namespace matchboost::tools
