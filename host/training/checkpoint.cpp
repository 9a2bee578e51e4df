#include "host/training/checkpoint.hpp"

#include "host/codebook/codebook.hpp"
#include "host/io/atomic_file.hpp"
#include "host/io/byte_stream.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

namespace matchboost::training {

namespace {

constexpr char kMagic[8] = {'M', 'B', 'C', 'K', 'P', 'T', '\0', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeader = 20;

void put_doubles(io::ByteWriter& w, const std::vector<double>& v) {
  w.u64(v.size());
  for (const double d : v) w.u64(std::bit_cast<std::uint64_t>(d));
}

std::vector<double> get_doubles(io::ByteReader& r, const std::string& what) {
  const std::uint64_t n = r.u64(what + " count");
  if (n > r.remaining() / 8) r.fail(what + " count " + std::to_string(n) + " exceeds the file");
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& d : v) d = std::bit_cast<double>(r.u64(what));
  return v;
}

}  // namespace

void save_checkpoint(const std::string& path, const Checkpoint& c) {
  io::ByteWriter w;
  w.raw(kMagic, sizeof kMagic);
  w.u32(kVersion);
  w.u64(0);
  w.u32(static_cast<std::uint32_t>(c.fingerprint.size()));
  w.raw(c.fingerprint.data(), c.fingerprint.size());
  const std::vector<unsigned char> model_bytes = model::encode_model(c.model);
  w.u64(model_bytes.size());
  w.raw(model_bytes);
  put_doubles(w, c.state.weights);
  put_doubles(w, c.state.losses);
  w.u64(std::bit_cast<std::uint64_t>(c.state.log_loss));
  w.patch_u64(12, w.bytes().size() - kHeader);
  w.u64(codebook::fnv1a64(w.bytes()));
  io::write_file_atomically(path, w.bytes());
}

Checkpoint load_checkpoint(const std::string& path) {
  const std::string text = io::read_file(path);
  const std::span<const unsigned char> bytes(reinterpret_cast<const unsigned char*>(text.data()), text.size());
  auto fail = [&](const std::string& problem) -> void { throw std::runtime_error(path + ": " + problem); };
  if (bytes.size() < kHeader + 8) fail("too short for a training checkpoint (" + std::to_string(bytes.size()) + " bytes)");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) fail("not a matchboost training checkpoint (bad magic)");
  const std::uint32_t version = io::load_u32_le(bytes.data() + 8);
  if (version != kVersion) fail("unsupported checkpoint version " + std::to_string(version));
  const std::uint64_t payload = io::load_u64_le(bytes.data() + 12);
  if (payload != bytes.size() - kHeader - 8) fail("truncated or oversized (payload size does not match the file)");
  if (io::load_u64_le(bytes.data() + kHeader + payload) != codebook::fnv1a64(bytes.first(kHeader + payload)))
    fail("checksum mismatch (the file is corrupted)");

  io::ByteReader r(path, "checkpoint", bytes.subspan(kHeader, static_cast<std::size_t>(payload)));
  Checkpoint c;
  const std::span<const unsigned char> fp = r.take(r.u32("fingerprint length"), "fingerprint");
  c.fingerprint.assign(reinterpret_cast<const char*>(fp.data()), fp.size());
  c.model = model::decode_model(r.take(r.u64("model length"), "model"), path);
  c.state.weights = get_doubles(r, "weight");
  c.state.losses = get_doubles(r, "loss");
  c.state.log_loss = std::bit_cast<double>(r.u64("log loss"));
  if (r.remaining() != 0) r.fail("trailing bytes after the last field");
  c.state.stumps = c.model.stumps;
  if (c.state.losses.size() != c.state.stumps.size() + 1) r.fail("loss history does not match the stump count");
  return c;
}

}  // namespace matchboost::training
