// libFuzzer target: io::decode_npy (what io::read_npy does with a file's bytes).
#include "fuzz/decode_or_reject.hpp"
#include "host/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return matchboost::fuzz::decode_or_reject(
      data, size, [](std::string_view bytes) { return matchboost::io::decode_npy(bytes, "fuzz.npy"); });
}
