// libFuzzer target: batch manifests (batch::parse_manifest), with and without a base
// folder to resolve relative paths against.
#include "fuzz/decode_or_reject.hpp"
#include "host/batch/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using matchboost::batch::parse_manifest;
  matchboost::fuzz::decode_or_reject(data, size, [](std::string_view text) { return parse_manifest(text, "", "fuzz.txt"); });
  return matchboost::fuzz::decode_or_reject(
      data, size, [](std::string_view text) { return parse_manifest(text, "/data/base", "fuzz.txt"); });
}
