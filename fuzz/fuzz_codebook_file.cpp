// libFuzzer target: codebook files (codebook::decode_codebooks), as given and with their
// framing repaired (framing.hpp). Anything but std::runtime_error escaping is a finding.
#include "fuzz/framing.hpp"

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace matchboost;
  std::vector<unsigned char> bytes(data, data + size);
  for (int repaired = 0; repaired < 2; ++repaired) {
    if (repaired) fuzz::repair_codebook_file(bytes);
    try {
      (void)codebook::decode_codebooks(bytes, "fuzz.mbcb");
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
