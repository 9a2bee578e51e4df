// Hostile bytes for the readers fuzz/ fuzzes: each must be refused with a
// std::runtime_error that names its source, never a crash. The fuzzers (scripts/fuzz.sh)
// have found no crashing input so far; any they find belongs here as a case of its own.
// Also checks that the fuzz harness's framing repair (fuzz/framing.hpp) lets a mutated
// model or codebook file past the size and checksum checks to the record parsers.

#include "fuzz/framing.hpp"
#include "host/batch/manifest.hpp"
#include "host/io/flo.hpp"
#include "host/io/npy.hpp"
#include "host/io/pfm.hpp"
#include "host/model/model.hpp"
#include "host/model/random_model.hpp"
#include "stack_fixtures.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace matchboost {
namespace {

using namespace std::string_literals;  // "..."s keeps embedded NUL bytes

// The message `decode` throws as std::runtime_error ("" if it returns or throws
// anything else, which fails the test).
std::string rejection(const std::function<void()>& decode) {
  try {
    decode();
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    return e.what();
  } catch (...) {
    ADD_FAILURE() << "threw something other than std::runtime_error";
  }
  return "";
}

void expect_rejected(const std::function<void()>& decode, const std::string& expected) {
  const std::string message = rejection(decode);
  EXPECT_EQ(message.rfind("src", 0), 0u) << message;  // names the source first
  EXPECT_NE(message.find(expected), std::string::npos) << message;
}

TEST(HostileInput, PfmHeadersAndData) {
  const auto pfm = [](std::string bytes) { return [bytes] { io::decode_pfm(bytes, "src"); }; };
  expect_rejected(pfm(""), "not a PFM file");
  expect_rejected(pfm("Pf"), "no whitespace before the width");
  expect_rejected(pfm("Pf\n1048577 1\n-1\n"), "is not an integer in [1, 2^20]");
  expect_rejected(pfm("Pf\n1 1\nnan\n" + std::string(4, '\0')), "scale must be a non-zero number");
  expect_rejected(pfm("PF\n1048576 1048576\n-1\n"), "truncated PFM file");  // 2^40 pixels announced, none there
  expect_rejected(pfm("Pf\n1 1\n-1"), "no whitespace after the scale");
}

TEST(HostileInput, FloSizes) {
  const auto flo = [](std::string bytes) { return [bytes] { io::decode_flo(bytes, "src"); }; };
  expect_rejected(flo("PIE"), "not a .flo file");
  expect_rejected(flo("PIEH\xff\xff\xff\x7f\x01\0\0\0"s), "is not in [1, 2^20]");
  expect_rejected(flo("PIEH\0\0\0\x80\x01\0\0\0"s), "is not in [1, 2^20]");  // negative width
  expect_rejected(flo("PIEH\x01\0\0\0\x01\0\0\0\0\0\0\0"s), "truncated .flo file");
}

TEST(HostileInput, NpyHeaders) {
  const auto npy = [](const std::string& dict, const std::string& data = "") {
    std::string bytes = "\x93NUMPY\x01\0"s;
    bytes += static_cast<char>(dict.size() & 0xFF);
    bytes += static_cast<char>(dict.size() >> 8);
    bytes += dict + data;
    return [bytes] { io::decode_npy(bytes, "src"); };
  };
  expect_rejected(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296, 4294967296), }"),
                  "has too many elements");
  expect_rejected(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999999,), }"),
                  "shape extent too large");
  expect_rejected(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", "abc"), "truncated .npy file");
  expect_rejected(npy("{'descr': '<f4', 'fortran_order': Fals"), "expected True or False");
  expect_rejected(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (), }", "12345678"), "unsupported .npy dtype");
  std::string long_header = "\x93NUMPY\x02\0\xff\xff\xff\xff"s;
  expect_rejected([long_header] { io::decode_npy(long_header, "src"); }, "truncated .npy file");
}

TEST(HostileInput, ManifestLines) {
  const auto manifest = [](std::string text) { return [text] { batch::parse_manifest(text, "/base", "src"); }; };
  expect_rejected(manifest("a.png b.png\n\"x\0y\" b.png\n"s), "src:2: a NUL byte");
  expect_rejected(manifest("\"a.png b.png"), "src:1: unterminated quote");
  expect_rejected(manifest("\"a\"b c"), "a closing quote must end its field");
  expect_rejected(manifest("a b ..\n"), "is not a folder name");
  expect_rejected(manifest("a b \"x\\\"/y\"\n"), "holds a '/'");
  expect_rejected(manifest("# nothing\n\n"), "lists no pair");
}

class FuzzFraming : public ::testing::Test {
 protected:
  static std::vector<unsigned char> model_file() {
    const StackConfig config = testing::sampled_config(testing::textured_image(24, 16, 5), 8);
    model::RandomModelParams params;
    params.stumps = 3;
    return model::encode_model(model::random_model({config.codebooks.begin(), config.codebooks.end()}, params));
  }
  // One byte inserted at `at`.
  static std::vector<unsigned char> inserted(std::vector<unsigned char> bytes, std::size_t at) {
    bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), 0x5a);
    return bytes;
  }
};

TEST_F(FuzzFraming, RepairedFilesReachTheRecordParsers) {
  const std::vector<unsigned char> model = model_file();
  ASSERT_NO_THROW(model::decode_model(model, "src"));
  // A byte before the checksum: as given, the framing refuses it; repaired, the payload
  // parser finds the byte it does not expect.
  std::vector<unsigned char> longer = inserted(model, model.size() - 8);
  expect_rejected([&] { model::decode_model(longer, "src"); }, "corrupt model file");
  fuzz::repair_model_file(longer);
  expect_rejected([&] { model::decode_model(longer, "src"); }, "1 unused bytes after the training_config");

  // A byte at the end of the embedded codebook file, its length field (at 20) one more:
  // repaired, the codebook parser itself reports it.
  std::vector<unsigned char> books = inserted(model, 28 + io::load_u64_le(model.data() + 20) - 8);
  fuzz::store_u64_le(books.data() + 20, io::load_u64_le(model.data() + 20) + 1);
  fuzz::repair_model_file(books);
  expect_rejected([&] { model::decode_model(books, "src"); }, "1 unused bytes after the last codebook");
}

}  // namespace
}  // namespace matchboost
