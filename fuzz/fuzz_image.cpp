// libFuzzer target: io::decode_image (PNG through libpng, JPEG through libjpeg-turbo,
// PGM/PPM): what io::read_image_unchanged does with a file's bytes.
#include "fuzz/decode_or_reject.hpp"
#include "host/io/image_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return matchboost::fuzz::decode_or_reject(
      data, size, [](std::string_view bytes) { return matchboost::io::decode_image(bytes, "fuzz.image"); });
}
