// libFuzzer target: io::decode_flo (what io::read_flo does with a file's bytes).
#include "fuzz/decode_or_reject.hpp"
#include "host/io/flo.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return matchboost::fuzz::decode_or_reject(
      data, size, [](std::string_view bytes) { return matchboost::io::decode_flo(bytes, "fuzz.flo"); });
}
