#pragma once
// The body of the fuzz targets of the readers that decode one buffer (PFM, .flo, .npy,
// manifests): `decode` must return or throw std::runtime_error; anything else escaping
// (another exception, a crash, a sanitizer report) is a finding.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace matchboost::fuzz {

template <typename Decode>
int decode_or_reject(const std::uint8_t* data, std::size_t size, Decode&& decode) {
  try {
    (void)decode(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const std::runtime_error&) {
  }
  return 0;
}

}  // namespace matchboost::fuzz
