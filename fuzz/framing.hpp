#pragma once
// Fuzzing the checksummed binary formats (codebook and model files) past their framing:
// random bytes almost never carry a consistent payload size and a matching FNV-1a-64,
// so without help the fuzzer would only ever exercise the header checks. These rewrite
// an input's size fields and checksums to match its length, so that the mutations reach
// the record parsers. The targets decode both the input as given and the repaired copy.

#include "host/codebook/codebook.hpp"
#include "host/io/byte_order.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace matchboost::fuzz {

inline void store_u64_le(unsigned char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

// A file of `header` bytes with a u64 payload size at `size_at`, the payload, and the
// FNV-1a-64 of everything before it in the last 8 bytes: sets both to fit `bytes`.
inline void repair_frame(std::span<unsigned char> bytes, std::size_t header, std::size_t size_at) {
  if (bytes.size() < header + 8) return;
  store_u64_le(bytes.data() + size_at, bytes.size() - header - 8);
  store_u64_le(bytes.data() + bytes.size() - 8, codebook::fnv1a64(bytes.first(bytes.size() - 8)));
}

// Codebook file (codebook.hpp): 24-byte header, payload size at 16.
inline void repair_codebook_file(std::span<unsigned char> bytes) { repair_frame(bytes, 24, 16); }

// Model file (model.hpp): 20-byte header, payload size at 12; the payload opens with the
// embedded codebook file's length (u64) and the codebook file, repaired first.
inline void repair_model_file(std::span<unsigned char> bytes) {
  constexpr std::size_t kHeader = 20, kBlobAt = kHeader + 8;
  if (bytes.size() < kBlobAt + 8) return;
  const std::uint64_t blob = io::load_u64_le(bytes.data() + kHeader);
  if (blob <= bytes.size() - kBlobAt - 8) repair_codebook_file(bytes.subspan(kBlobAt, static_cast<std::size_t>(blob)));
  repair_frame(bytes, kHeader, 12);
}

}  // namespace matchboost::fuzz
