#include "host/model/model.hpp"

#include "host/features/fine_channels.hpp"
#include "host/features/texton.hpp"
#include "host/io/atomic_file.hpp"
#include "host/io/byte_stream.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace matchboost::model {
namespace {

constexpr std::size_t kHeaderBytes = 20;
constexpr std::size_t kChecksumBytes = 8;
constexpr std::size_t kRectangleBytes = 16;
constexpr std::size_t kStumpBytesV1 = 24, kStumpBytes = 28;

std::string rect_text(const box::BoxRect& r) {
  return "[" + std::to_string(r.x0) + ", " + std::to_string(r.x1) + ") x [" + std::to_string(r.y0) + ", " +
         std::to_string(r.y1) + ")";
}

}  // namespace

const codebook::Codebook& bag_codebook(const Model& model, Representation bag) {
  const int index = static_cast<int>(bag);
  if (index < 0 || index >= kBagsOfWords)
    throw std::invalid_argument(std::string("model: ") + (index == kBagsOfWords ? "texton_mean" : "this representation") +
                                " is not a bag of words");
  const char* name = kBagDescriptorNames[static_cast<std::size_t>(index)];
  for (const codebook::Codebook& c : model.codebooks)
    if (c.descriptor == name) return c;
  throw std::invalid_argument(std::string("model: no '") + name + "' codebook");
}

std::uint32_t channel_count(const Model& model, Representation r) {
  if (r == Representation::texton_mean)
    return features::kTextonDims + static_cast<std::uint32_t>(model.fine.count());
  const int words = bag_codebook(model, r).words;
  return words > 0 ? static_cast<std::uint32_t>(words) : 0u;
}

void validate(const Model& model) {
  // Codebooks: the four names, once each.
  if (model.codebooks.size() != kBagDescriptorNames.size())
    throw std::invalid_argument("model: " + std::to_string(model.codebooks.size()) +
                                " codebooks; expected exactly four (texton, sift, ltp, selfsim)");
  std::array<bool, kBagsOfWords> seen{};
  for (const codebook::Codebook& c : model.codebooks) {
    std::size_t which = kBagDescriptorNames.size();
    for (std::size_t n = 0; n < kBagDescriptorNames.size(); ++n)
      if (c.descriptor == kBagDescriptorNames[n]) which = n;
    if (which == kBagDescriptorNames.size())
      throw std::invalid_argument("model: codebook '" + c.descriptor +
                                  "' is not one of the bag-of-words descriptors (texton, sift, ltp, selfsim)");
    if (seen[which]) throw std::invalid_argument("model: codebook '" + c.descriptor + "' appears twice");
    seen[which] = true;
    if (c.words < 1 || c.dims < 1 ||
        c.centres.size() != static_cast<std::size_t>(c.words) * static_cast<std::size_t>(c.dims))
      throw std::invalid_argument("model: codebook '" + c.descriptor + "' has " + std::to_string(c.words) +
                                  " words of " + std::to_string(c.dims) + " dims and " +
                                  std::to_string(c.centres.size()) + " centre values");
  }
  // Everything else about a vocabulary (finite centres, a positive kernel width, valid
  // dimension scales) is what its encoding checks.
  try {
    codebook::encode_codebooks(model.codebooks);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("model: ") + e.what());
  }
  if (model.cell < 1) throw std::invalid_argument("model: cell size " + std::to_string(model.cell) + " is below 1");
  features::check_fine_channels(model.fine, "model");

  for (int r = 0; r < kRepresentations; ++r) {
    const auto& rects = model.rectangles[static_cast<std::size_t>(r)];
    const std::string rep = representation_name(static_cast<Representation>(r));
    for (std::size_t k = 0; k < rects.size(); ++k) {
      const box::BoxRect& rect = rects[k];
      if (!(rect.x0 < rect.x1) || !(rect.y0 < rect.y1))
        throw std::invalid_argument("model: " + rep + " rectangle " + std::to_string(k) + " " + rect_text(rect) +
                                    " is empty");
      for (const int v : {rect.x0, rect.y0, rect.x1, rect.y1})
        if (v < -kMaxRectangleCoordinate || v > kMaxRectangleCoordinate)
          throw std::invalid_argument("model: " + rep + " rectangle " + std::to_string(k) + " " + rect_text(rect) +
                                      " has a corner beyond ±" + std::to_string(kMaxRectangleCoordinate));
    }
  }

  std::array<std::uint32_t, kRepresentations> channels{};
  for (int r = 0; r < kRepresentations; ++r)
    channels[static_cast<std::size_t>(r)] = channel_count(model, static_cast<Representation>(r));
  // Sum of |a| + |b| so far, checked after every stump: each term is at most 2^32, so
  // it stays far inside int64.
  std::int64_t magnitude = 0;
  constexpr std::int64_t kLimit = std::int64_t{1} << 31;
  for (std::size_t m = 0; m < model.stumps.size(); ++m) {
    const Stump& s = model.stumps[m];
    const std::string which = "model: stump " + std::to_string(m);
    const int r = static_cast<int>(s.representation);
    if (r < 0 || r >= kRepresentations)
      throw std::invalid_argument(which + " has representation " + std::to_string(r) + "; it must be 0..4");
    const auto ri = static_cast<std::size_t>(r);
    const std::string rep = representation_name(s.representation);
    if (s.rectangle >= model.rectangles[ri].size())
      throw std::invalid_argument(which + " reads " + rep + " rectangle " + std::to_string(s.rectangle) + " of " +
                                  std::to_string(model.rectangles[ri].size()));
    if (s.channel >= channels[ri])
      throw std::invalid_argument(which + " reads " + rep + " channel " + std::to_string(s.channel) + " of " +
                                  std::to_string(channels[ri]));
    if (!std::isfinite(s.theta)) throw std::invalid_argument(which + " has a non-finite theta");
    const std::int64_t a = s.a, b = s.b;
    if (a + b < std::numeric_limits<std::int32_t>::min() || a + b > std::numeric_limits<std::int32_t>::max())
      throw std::invalid_argument(which + ": a + b = " + std::to_string(a + b) + " overflows int32");
    magnitude += (a < 0 ? -a : a) + (b < 0 ? -b : b);
    if (magnitude >= kLimit)
      throw std::invalid_argument(which + ": the sum of |a| + |b| over stumps 0.." + std::to_string(m) + " reaches " +
                                  std::to_string(magnitude) + ", not below 2^31: accumulating H in int32 could overflow");
  }
}

std::vector<unsigned char> encode_model(const Model& model) {
  validate(model);
  io::ByteWriter out;
  out.raw(std::span(reinterpret_cast<const unsigned char*>(kModelMagic), sizeof kModelMagic));
  // A model without fine channels is written as version 2, byte for byte as before
  // they existed (its hash, which batch runs record, stays the same).
  const bool fine = model.fine.count() > 0;
  out.u32(fine ? kModelFormatVersion : 2u);
  out.u64(0);  // payload size, patched below
  const std::vector<unsigned char> books = codebook::encode_codebooks(model.codebooks);
  out.u64(books.size());
  out.raw(books);
  out.i32(model.cell);
  if (fine) {
    out.u32(model.fine.lab ? 1u : 0u);
    out.u32(static_cast<std::uint32_t>(model.fine.census_width));
    out.u32(static_cast<std::uint32_t>(model.fine.census_height));
  }
  for (const auto& rects : model.rectangles) {
    out.u32(static_cast<std::uint32_t>(rects.size()));  // < 2^32: validate() bounds stumps, memory bounds these
    for (const box::BoxRect& r : rects) {
      out.i32(r.x0);
      out.i32(r.y0);
      out.i32(r.x1);
      out.i32(r.y1);
    }
  }
  if (model.stumps.size() > std::numeric_limits<std::uint32_t>::max() ||
      model.training_config.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("model: too many stumps or too long a training_config for the file format");
  out.u32(static_cast<std::uint32_t>(model.stumps.size()));
  for (const Stump& s : model.stumps) {
    out.u32(static_cast<std::uint32_t>(s.representation));
    out.u32(s.rectangle);
    out.u32(s.channel);
    out.f32(s.theta);
    out.i32(s.a);
    out.i32(s.b);
    out.u32(s.absolute ? 1u : 0u);
  }
  out.u32(static_cast<std::uint32_t>(model.training_config.size()));
  out.raw(std::span(reinterpret_cast<const unsigned char*>(model.training_config.data()), model.training_config.size()));
  out.patch_u64(12, out.bytes().size() - kHeaderBytes);
  out.u64(codebook::fnv1a64(out.bytes()));
  return std::move(out.bytes());
}

Model decode_model(std::span<const unsigned char> bytes, const std::string& source_name) {
  const std::string& source = source_name;
  // Header: magic and version decide whether anything else can be interpreted.
  if (bytes.size() >= sizeof kModelMagic && std::memcmp(bytes.data(), kModelMagic, sizeof kModelMagic) != 0)
    throw std::runtime_error(source + ": not a matchboost model file (wrong magic)");
  if (bytes.size() < kHeaderBytes)
    throw std::runtime_error(source + ": truncated model file: " + std::to_string(bytes.size()) +
                             " bytes, shorter than the " + std::to_string(kHeaderBytes) + "-byte header");
  const std::uint32_t version = io::load_u32_le(bytes.data() + 8);
  if (version < kOldestModelFormatVersion || version > kModelFormatVersion)
    throw std::runtime_error(source + ": unsupported model format version " + std::to_string(version) +
                             " (this build reads versions " + std::to_string(kOldestModelFormatVersion) + " to " +
                             std::to_string(kModelFormatVersion) + ")");
  const std::size_t stump_bytes = version == 1 ? kStumpBytesV1 : kStumpBytes;
  const std::uint64_t payload_size = io::load_u64_le(bytes.data() + 12);
  const std::uint64_t framing = kHeaderBytes + kChecksumBytes;
  if (bytes.size() < framing)
    throw std::runtime_error(source + ": truncated model file: " + std::to_string(bytes.size()) +
                             " bytes, too short for a header and a checksum (" + std::to_string(framing) + " bytes)");
  const std::uint64_t present = bytes.size() - framing;
  if (payload_size != present)  // compared without forming framing + payload_size, which could overflow
    throw std::runtime_error(source + (payload_size > present ? ": truncated model file: " : ": corrupt model file: ") +
                             std::to_string(bytes.size()) + " bytes, but its header announces a " +
                             std::to_string(payload_size) + "-byte payload plus " + std::to_string(framing) +
                             " bytes of header and checksum");
  const auto covered = bytes.first(bytes.size() - kChecksumBytes);
  if (codebook::fnv1a64(covered) != io::load_u64_le(bytes.data() + covered.size()))
    throw std::runtime_error(source + ": corrupt model file: checksum mismatch");

  io::ByteReader in(source, "model", covered.subspan(kHeaderBytes));
  Model model;
  const std::uint64_t book_bytes = in.u64("codebook blob length");
  model.codebooks = codebook::decode_codebooks(in.take(book_bytes, "codebook blob"), source + " (embedded codebooks)");
  model.cell = in.i32("cell");
  if (version >= 3) {
    const std::uint32_t lab = in.u32("fine channels' Lab flag");
    if (lab > 1) in.fail("fine channels' Lab flag is " + std::to_string(lab) + "; it must be 0 or 1");
    model.fine.lab = lab == 1;
    const std::uint32_t width = in.u32("fine channels' census width"), height = in.u32("fine channels' census height");
    if (width > 64 || height > 64) in.fail("fine channels' census window " + std::to_string(width) + " x " +
                                           std::to_string(height) + " is larger than 64 bits allow");
    model.fine.census_width = static_cast<int>(width);
    model.fine.census_height = static_cast<int>(height);
  }
  for (int r = 0; r < kRepresentations; ++r) {
    const std::string rep = representation_name(static_cast<Representation>(r));
    const std::uint32_t n = in.count(kRectangleBytes, rep + " rectangles");
    auto& rects = model.rectangles[static_cast<std::size_t>(r)];
    rects.resize(n);
    for (box::BoxRect& rect : rects) {
      const auto d = in.take(kRectangleBytes, rep + " rectangle");
      rect.x0 = static_cast<std::int32_t>(io::load_u32_le(d.data()));
      rect.y0 = static_cast<std::int32_t>(io::load_u32_le(d.data() + 4));
      rect.x1 = static_cast<std::int32_t>(io::load_u32_le(d.data() + 8));
      rect.y1 = static_cast<std::int32_t>(io::load_u32_le(d.data() + 12));
    }
  }
  const std::uint32_t stumps = in.count(stump_bytes, "stumps");
  model.stumps.resize(stumps);
  for (std::uint32_t m = 0; m < stumps; ++m) {
    const auto d = in.take(stump_bytes, "stump");
    Stump& s = model.stumps[m];
    const std::uint32_t rep = io::load_u32_le(d.data());
    if (rep >= static_cast<std::uint32_t>(kRepresentations))
      in.fail("stump " + std::to_string(m) + " has representation " + std::to_string(rep) + "; it must be 0..4");
    s.representation = static_cast<Representation>(rep);
    s.rectangle = io::load_u32_le(d.data() + 4);
    s.channel = io::load_u32_le(d.data() + 8);
    s.theta = std::bit_cast<float>(io::load_u32_le(d.data() + 12));
    s.a = static_cast<std::int32_t>(io::load_u32_le(d.data() + 16));
    s.b = static_cast<std::int32_t>(io::load_u32_le(d.data() + 20));
    if (version >= 2) {
      const std::uint32_t difference = io::load_u32_le(d.data() + 24);
      if (difference > 1) in.fail("stump " + std::to_string(m) + " has difference kind " + std::to_string(difference) + "; it must be 0 or 1");
      s.absolute = difference == 1;
    }
  }
  const std::uint32_t config_bytes = in.u32("training_config length");
  const auto config = in.take(config_bytes, "training_config");
  model.training_config.assign(config.begin(), config.end());
  if (in.remaining() != 0) in.fail(std::to_string(in.remaining()) + " unused bytes after the training_config");
  try {
    validate(model);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": invalid model: " + e.what());
  }
  return model;
}

void save_model(const std::string& path, const Model& model) {
  const std::vector<unsigned char> bytes = encode_model(model);  // throws before any file exists
  io::write_file_atomically(path, bytes);
}

Model load_model(const std::string& path) {
  // io::read_file reads what is there; no size field is trusted before decode_model
  // has checked it against these bytes.
  const std::string bytes = io::read_file(path);
  return decode_model(std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()), path);
}

std::string model_hash(const Model& model) {
  const std::uint64_t hash = codebook::fnv1a64(encode_model(model));
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text(16, '0');
  for (std::size_t i = 0; i < 16; ++i) text[i] = kHex[(hash >> (4 * (15 - i))) & 0xF];
  return text;
}

}  // namespace matchboost::model
