// libFuzzer target: model files (model::decode_model), as given and with their framing
// (and the embedded codebook file's) repaired. Anything but std::runtime_error escaping
// is a finding.
#include "fuzz/framing.hpp"
#include "host/model/model.hpp"

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace matchboost;
  std::vector<unsigned char> bytes(data, data + size);
  for (int repaired = 0; repaired < 2; ++repaired) {
    if (repaired) fuzz::repair_model_file(bytes);
    try {
      (void)model::decode_model(bytes, "fuzz.mbm");
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
