// libFuzzer target: io::decode_pfm (what io::read_pfm does with a file's bytes).
#include "fuzz/decode_or_reject.hpp"
#include "host/io/pfm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return matchboost::fuzz::decode_or_reject(
      data, size, [](std::string_view bytes) { return matchboost::io::decode_pfm(bytes, "fuzz.pfm"); });
}
