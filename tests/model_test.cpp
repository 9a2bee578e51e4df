#include "file_format_helpers.hpp"
#include "host/model/model.hpp"
#include "host/features/fine_channels.hpp"
#include "host/model/random_model.hpp"
#include "host/model/training_record.hpp"
#include "host/stumps/classifier.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <tuple>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

namespace matchboost::model {
namespace {

using codebook::Codebook;
using namespace testing;  // the file helpers and TempFolderTest

class ModelFile : public TempFolderTest {};

// The four vocabularies, small, in an unusual order, with sigma and dimension scales.
std::vector<Codebook> small_codebooks(int words = 5) {
  std::vector<Codebook> books = {make_codebook("sift", words, 4, 1.0f), make_codebook("texton", words + 1, 3, 0.5f),
                                 make_codebook("selfsim", words + 2, 2, -2.0f), make_codebook("ltp", words + 3, 1, 7.0f)};
  books[1].sigma = 0.1234567f;
  books[1].dim_scale = {0.25f, 3.5f, std::numeric_limits<float>::min()};
  books[2].sigma = 17.5f;
  books[0].centres[0] = -0.0f;
  books[0].centres[1] = std::numeric_limits<float>::denorm_min();
  return books;
}

// A hand-made model with every kind of field and awkward values.
Model sample_model() {
  Model m;
  m.codebooks = small_codebooks();
  m.cell = 3;
  m.rectangles[0] = {{-2, -3, 1, 4}, {0, 0, 1, 1}};
  m.rectangles[1] = {{5, 6, 7, 8}};
  m.rectangles[2] = {};
  m.rectangles[3] = {{-kMaxRectangleCoordinate, -1, kMaxRectangleCoordinate, 0}};
  m.rectangles[4] = {{-24, -24, 0, 0}, {3, -1, 4, 9}, {-1, -1, 2, 2}};
  m.stumps = {
      {Representation::texton_words, 1, 5, -0.0f, kStumpOne, -kStumpOne},  // channel 5 < 6 texton words
      {Representation::sift_words, 0, 4, std::numeric_limits<float>::denorm_min(), 123456789, -23456789},
      {Representation::selfsim_words, 0, 6, 0.1f, -1000000, 0, true},
      {Representation::texton_mean, 2, 16, -9.75f, 1, -1, true},  // absolute
      {Representation::texton_mean, 0, 0, std::numeric_limits<float>::max(), 0, 7},
  };
  m.training_config = std::string("{\"rounds\": 5, \"note\": \"caf\xC3\xA9\"}") + '\0' + "tail";
  return m;
}

#define EXPECT_LOAD_FAILS(path, problem) EXPECT_LOAD_FAILS_WITH(load_model, path, problem)

void expect_identical(const Model& a, const Model& b) {
  ASSERT_EQ(a.codebooks.size(), b.codebooks.size());
  for (std::size_t i = 0; i < a.codebooks.size(); ++i) {
    const Codebook &x = a.codebooks[i], &y = b.codebooks[i];
    EXPECT_EQ(x.descriptor, y.descriptor);
    EXPECT_EQ(x.words, y.words);
    EXPECT_EQ(x.dims, y.dims);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(x.sigma), std::bit_cast<std::uint32_t>(y.sigma));
    ASSERT_EQ(x.dim_scale.size(), y.dim_scale.size());
    // memcmp on the null data() of an empty vector is undefined (UBSan reports it).
    if (!x.dim_scale.empty()) {
      EXPECT_EQ(std::memcmp(x.dim_scale.data(), y.dim_scale.data(), x.dim_scale.size() * sizeof(float)), 0);
    }
    ASSERT_EQ(x.centres.size(), y.centres.size());
    if (!x.centres.empty()) {
      EXPECT_EQ(std::memcmp(x.centres.data(), y.centres.data(), x.centres.size() * sizeof(float)), 0);
    }
  }
  EXPECT_EQ(a.cell, b.cell);
  for (std::size_t r = 0; r < a.rectangles.size(); ++r) {
    ASSERT_EQ(a.rectangles[r].size(), b.rectangles[r].size()) << "representation " << r;
    for (std::size_t k = 0; k < a.rectangles[r].size(); ++k) {
      const box::BoxRect &x = a.rectangles[r][k], &y = b.rectangles[r][k];
      EXPECT_TRUE(x.x0 == y.x0 && x.y0 == y.y0 && x.x1 == y.x1 && x.y1 == y.y1) << "rectangle " << r << "/" << k;
    }
  }
  ASSERT_EQ(a.stumps.size(), b.stumps.size());
  for (std::size_t m = 0; m < a.stumps.size(); ++m) {
    const Stump &x = a.stumps[m], &y = b.stumps[m];
    EXPECT_EQ(x.representation, y.representation) << "stump " << m;
    EXPECT_EQ(x.rectangle, y.rectangle) << "stump " << m;
    EXPECT_EQ(x.channel, y.channel) << "stump " << m;
    EXPECT_EQ(std::bit_cast<std::uint32_t>(x.theta), std::bit_cast<std::uint32_t>(y.theta)) << "stump " << m;
    EXPECT_EQ(x.a, y.a) << "stump " << m;
    EXPECT_EQ(x.b, y.b) << "stump " << m;
    EXPECT_EQ(x.absolute, y.absolute) << "stump " << m;
  }
  EXPECT_EQ(a.fine, b.fine);
  EXPECT_EQ(a.training_config, b.training_config);
}

// ---- what evaluating a model computes ----
// Evaluation computes only the bags of words some stump reads; training (which draws
// from all of them) every one.
TEST(ModelStackConfig, EvaluationComputesOnlyTheBagsTheStumpsRead) {
  const Model m = sample_model();  // stumps on texton, SIFT and self-similarity words and texton_mean
  const std::array<bool, kBagsOfWords> read{true, true, false, true};
  EXPECT_EQ(stack_config_to_evaluate(m).computed_bags, read);
  const std::array<bool, kBagsOfWords> all{true, true, true, true};
  EXPECT_EQ(stack_config_for(m).computed_bags, all);
  Model means_only = m;
  std::erase_if(means_only.stumps, [](const Stump& s) { return s.representation != Representation::texton_mean; });
  const std::array<bool, kBagsOfWords> none{false, false, false, false};
  EXPECT_EQ(stack_config_to_evaluate(means_only).computed_bags, none);
  EXPECT_EQ(stack_config_to_evaluate(means_only).cell, m.cell);
}

// ---- round trip and layout ----

TEST_F(ModelFile, RoundTripIsExact) {
  const Model model = sample_model();
  save_model(file("m.mbmodel"), model);
  const Model loaded = load_model(file("m.mbmodel"));
  expect_identical(loaded, model);
  EXPECT_EQ(encode_model(loaded), read_bytes(file("m.mbmodel")));
  EXPECT_EQ(folder_contents(), std::vector<std::string>{"m.mbmodel"});
}

// Fine channels make a version-3 file whose three fields follow the cell; the same model
// without them is the version-2 file it always was.
TEST_F(ModelFile, FineChannelsRoundTripAsVersionThree) {
  Model model = sample_model();
  model.fine = {true, 5, 3};  // 3 Lab + 14 census bits after the 17 texton responses
  EXPECT_EQ(channel_count(model, Representation::texton_mean), 17u + 3u + 14u);
  model.stumps.push_back({Representation::texton_mean, 1, 33, 0.5f, 2, -3, true});  // the last census bit
  save_model(file("fine.mbmodel"), model);
  const Bytes bytes = read_bytes(file("fine.mbmodel"));
  EXPECT_EQ(le32(bytes, 8), 3u);
  const std::size_t cell_at = 28 + le64(bytes, 20);
  EXPECT_EQ(le32(bytes, cell_at + 4), 1u);
  EXPECT_EQ(le32(bytes, cell_at + 8), 5u);
  EXPECT_EQ(le32(bytes, cell_at + 12), 3u);
  expect_identical(load_model(file("fine.mbmodel")), model);

  Model plain = model;
  plain.fine = {};
  plain.stumps.pop_back();
  const Bytes v2 = encode_model(plain);
  EXPECT_EQ(le32(v2, 8), 2u);
  EXPECT_EQ(v2, encode_model(sample_model()));
  EXPECT_EQ(bytes.size(), v2.size() + 12 + 28);
}

// Version 1 files (24-byte stumps, no difference field, signed stumps only) still load:
// the shipped change and flow models are version 1.
TEST_F(ModelFile, VersionOneFilesLoadAsSignedStumps) {
  Model model = sample_model();
  for (Stump& s : model.stumps) s.absolute = false;
  const Bytes v2 = encode_model(model);
  const std::size_t books = le64(v2, 20);
  std::size_t stumps_at = 28 + books + 4;
  for (const auto& rects : model.rectangles) stumps_at += 4 + 16 * rects.size();
  Bytes v1(v2.begin(), v2.begin() + static_cast<std::ptrdiff_t>(stumps_at + 4));
  for (std::size_t m = 0; m < model.stumps.size(); ++m) {
    const auto from = v2.begin() + static_cast<std::ptrdiff_t>(stumps_at + 4 + 28 * m);
    v1.insert(v1.end(), from, from + 24);
  }
  v1.insert(v1.end(), v2.begin() + static_cast<std::ptrdiff_t>(stumps_at + 4 + 28 * model.stumps.size()), v2.end());
  put_le32(v1, 8, 1);
  put_le64(v1, 12, v1.size() - 28);
  fix_checksum(v1);
  write_bytes(file("v1.mbmodel"), v1);
  expect_identical(load_model(file("v1.mbmodel")), model);
}

TEST_F(ModelFile, RandomModelRoundTripsExactly) {
  RandomModelParams p;
  p.seed = 99;
  const Model model = random_model(small_codebooks(), p);  // the paper's 5000 stumps, 200 rectangles
  save_model(file("r.mbmodel"), model);
  expect_identical(load_model(file("r.mbmodel")), model);
}

TEST_F(ModelFile, LayoutIsTheDocumentedLittleEndianOne) {
  const Model model = sample_model();
  save_model(file("m.mbmodel"), model);
  const Bytes b = read_bytes(file("m.mbmodel"));
  EXPECT_EQ(std::memcmp(b.data(), "MBMODEL\0", 8), 0);
  EXPECT_EQ(le32(b, 8), 2u);
  EXPECT_EQ(le64(b, 12), b.size() - 28);
  const Bytes books = codebook::encode_codebooks(model.codebooks);
  ASSERT_EQ(le64(b, 20), books.size());
  EXPECT_TRUE(std::equal(books.begin(), books.end(), b.begin() + 28));
  std::size_t at = 28 + books.size();
  EXPECT_EQ(le32(b, at), 3u);  // cell
  at += 4;
  for (const auto& rects : model.rectangles) {
    EXPECT_EQ(le32(b, at), rects.size());
    at += 4;
    for (const box::BoxRect& r : rects) {
      EXPECT_EQ(static_cast<std::int32_t>(le32(b, at)), r.x0);
      EXPECT_EQ(static_cast<std::int32_t>(le32(b, at + 4)), r.y0);
      EXPECT_EQ(static_cast<std::int32_t>(le32(b, at + 8)), r.x1);
      EXPECT_EQ(static_cast<std::int32_t>(le32(b, at + 12)), r.y1);
      at += 16;
    }
  }
  EXPECT_EQ(le32(b, at), model.stumps.size());
  at += 4;
  for (const Stump& s : model.stumps) {
    EXPECT_EQ(le32(b, at), static_cast<std::uint32_t>(s.representation));
    EXPECT_EQ(le32(b, at + 4), s.rectangle);
    EXPECT_EQ(le32(b, at + 8), s.channel);
    EXPECT_EQ(le32(b, at + 12), std::bit_cast<std::uint32_t>(s.theta));
    EXPECT_EQ(static_cast<std::int32_t>(le32(b, at + 16)), s.a);
    EXPECT_EQ(static_cast<std::int32_t>(le32(b, at + 20)), s.b);
    EXPECT_EQ(le32(b, at + 24), s.absolute ? 1u : 0u);
    at += 28;
  }
  EXPECT_EQ(le32(b, at), model.training_config.size());
  at += 4;
  EXPECT_EQ(std::string(b.begin() + static_cast<std::ptrdiff_t>(at),
                        b.begin() + static_cast<std::ptrdiff_t>(at + model.training_config.size())),
            model.training_config);
  at += model.training_config.size();
  ASSERT_EQ(at + 8, b.size());
  EXPECT_EQ(le64(b, at), codebook::fnv1a64(std::span<const unsigned char>(b.data(), at)));
}

TEST(ModelCodebookBlob, MatchesTheCodebookFileAndRoundTrips) {
  const auto books = small_codebooks();
  const Bytes blob = codebook::encode_codebooks(books);
  {
    const testing::TempFolder folder("matchboost-model-blob");
    codebook::save_codebooks(folder.file("c"), books);
    EXPECT_EQ(read_bytes(folder.file("c")), blob);
  }
  const auto back = codebook::decode_codebooks(blob, "blob");
  EXPECT_EQ(codebook::encode_codebooks(back), blob);
  const Bytes bad = flipped(blob, 40, 1);
  try {
    codebook::decode_codebooks(bad, "the blob");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "the blob: corrupt codebook file: checksum mismatch");
  }
}

TEST_F(ModelFile, HashIsStableAndTracksContent) {
  const Model model = sample_model();
  const std::string hash = model_hash(model);
  ASSERT_EQ(hash.size(), 16u);
  EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(model_hash(sample_model()), hash);
  save_model(file("m.mbmodel"), model);
  EXPECT_EQ(model_hash(load_model(file("m.mbmodel"))), hash);
  char expected[17];
  std::snprintf(expected, sizeof expected, "%016llx",
                static_cast<unsigned long long>(codebook::fnv1a64(read_bytes(file("m.mbmodel")))));
  EXPECT_EQ(hash, expected);
  Model changed = model;
  changed.stumps[3].theta = std::nextafter(changed.stumps[3].theta, 0.0f);
  EXPECT_NE(model_hash(changed), hash);
  changed = model;
  changed.training_config += " ";
  EXPECT_NE(model_hash(changed), hash);
}

// ---- corrupt files ----

TEST_F(ModelFile, TruncatedFileThrowsNamingTheFile) {
  save_model(file("full.mbmodel"), sample_model());
  const Bytes full = read_bytes(file("full.mbmodel"));
  // Empty, inside the magic, the header, the codebook blob length, the blob, the
  // stumps, the checksum.
  for (const std::size_t length : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{19}, std::size_t{20},
                                   std::size_t{27}, std::size_t{28}, std::size_t{60}, full.size() / 2,
                                   full.size() - 40, full.size() - 9, full.size() - 8, full.size() - 1}) {
    SCOPED_TRACE("truncated to " + std::to_string(length) + " of " + std::to_string(full.size()) + " bytes");
    const std::string path = file("cut.mbmodel");
    write_bytes(path, Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(length)));
    EXPECT_LOAD_FAILS(path, "truncated model file");
  }
}

TEST_F(ModelFile, EveryFlippedByteIsDetected) {
  RandomModelParams p;
  p.stumps = 3;
  p.rectangles_per_representation = 1;
  std::vector<Codebook> books = {make_codebook("texton", 2, 1, 0.0f), make_codebook("sift", 1, 2, 1.0f),
                                 make_codebook("ltp", 2, 1, 2.0f), make_codebook("selfsim", 1, 1, 3.0f)};
  books[0].dim_scale = {2.0f};
  Model model = random_model(books, p);
  model.training_config = "{\"rounds\": 3}";
  save_model(file("good.mbmodel"), model);
  const Bytes good = read_bytes(file("good.mbmodel"));
  ASSERT_LT(good.size(), 500u);
  const std::string path = file("flipped.mbmodel");
  for (std::size_t at = 0; at < good.size(); ++at) {
    SCOPED_TRACE("byte " + std::to_string(at) + " of " + std::to_string(good.size()));
    // Lowest and highest bit of every byte, parsed in memory (load_model is read_file +
    // decode_model); one flip in 16 also through a file, which is slow on some disks.
    for (const unsigned bit : {0x01u, 0x80u}) {
      const Bytes bad = flipped(good, at, bit);
      // A flipped version that this build also reads (2 -> 3) is caught by the checksum.
      const std::uint32_t version = le32(bad, 8);
      const bool readable = version >= kOldestModelFormatVersion && version <= kModelFormatVersion;
      const char* problem = at < 8                ? "wrong magic"
                            : at < 12 && !readable ? "unsupported model format version"
                            : at >= 12 && at < 20  ? "payload"
                                                   : "checksum mismatch";
      try {
        decode_model(bad, path);
        ADD_FAILURE() << "bit " << bit << ": no exception";
      } catch (const std::runtime_error& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
        EXPECT_NE(message.find(problem), std::string::npos) << message;
      }
      if (bit == 0x01u && at % 16 == 0) {
        write_bytes(path, bad);
        EXPECT_LOAD_FAILS(path, problem);
      }
    }
  }
}

TEST_F(ModelFile, WrongMagicThrows) {
  save_model(file("good.mbmodel"), sample_model());
  Bytes b = read_bytes(file("good.mbmodel"));
  std::memcpy(b.data(), "MBCODEBK", 8);  // a codebook file is not a model
  write_bytes(file("codebooks.mbmodel"), b);
  EXPECT_LOAD_FAILS(file("codebooks.mbmodel"), "not a matchboost model file (wrong magic)");
  write_bytes(file("short.mbmodel"), {'G', 'I', 'F', '8', '9', 'a', 0, 0, 1});
  EXPECT_LOAD_FAILS(file("short.mbmodel"), "not a matchboost model file (wrong magic)");
}

TEST_F(ModelFile, WrongVersionThrows) {
  save_model(file("good.mbmodel"), sample_model());
  Bytes b = read_bytes(file("good.mbmodel"));
  put_le32(b, 8, 4);
  fix_checksum(b);  // a well-formed file from a newer format
  write_bytes(file("v4.mbmodel"), b);
  EXPECT_LOAD_FAILS(file("v4.mbmodel"), "unsupported model format version 4 (this build reads versions 1 to 3)");
  put_le32(b, 8, 0);
  fix_checksum(b);
  write_bytes(file("v0.mbmodel"), b);
  EXPECT_LOAD_FAILS(file("v0.mbmodel"), "unsupported model format version 0 (this build reads versions 1 to 3)");
}

TEST_F(ModelFile, CorruptFieldsBehindAValidChecksumAreRejectedWithoutAllocating) {
  const Model model = sample_model();
  save_model(file("good.mbmodel"), model);
  const Bytes good = read_bytes(file("good.mbmodel"));
  const std::size_t books = le64(good, 20);
  const std::size_t cell_at = 28 + books;
  std::size_t stumps_at = cell_at + 4;
  for (const auto& rects : model.rectangles) stumps_at += 4 + 16 * rects.size();
  const std::size_t config_at = stumps_at + 4 + 28 * model.stumps.size();

  const auto expect = [&](const std::string& name, const std::function<void(Bytes&)>& corrupt,
                          const std::string& problem) {
    SCOPED_TRACE(name);
    Bytes b = good;
    corrupt(b);
    fix_checksum(b);
    write_bytes(file(name), b);
    EXPECT_LOAD_FAILS(file(name), problem);
  };
  expect("payload", [](Bytes& b) { put_le64(b, 12, std::uint64_t{1} << 62); }, "truncated model file");
  expect("blob", [](Bytes& b) { put_le64(b, 20, ~std::uint64_t{0}); }, "codebook blob needs");
  expect("blob-short", [](Bytes& b) { put_le64(b, 20, 100); }, "embedded codebooks");
  expect("rects", [&](Bytes& b) { put_le32(b, cell_at + 4, 0xFFFFFFFFu); }, "4294967295 texton_words rectangles");
  expect("stumps", [&](Bytes& b) { put_le32(b, stumps_at, 0x7FFFFFFFu); }, "2147483647 stumps of 28 bytes cannot fit");
  expect("config", [&](Bytes& b) { put_le32(b, config_at, 0xFFFFFFF0u); }, "training_config needs 4294967280 bytes");
  expect("unused", [&](Bytes& b) { put_le32(b, config_at, 3); }, "unused bytes after the training_config");
  expect("representation", [&](Bytes& b) { put_le32(b, stumps_at + 4, 7); }, "stump 0 has representation 7");
  expect("channel", [&](Bytes& b) { put_le32(b, stumps_at + 4 + 8, 6); }, "invalid model: model: stump 0 reads texton_words channel 6 of 6");
  expect("cell", [&](Bytes& b) { put_le32(b, cell_at, 0); }, "invalid model: model: cell size 0");
  expect("difference", [&](Bytes& b) { put_le32(b, stumps_at + 4 + 24, 2); }, "stump 0 has difference kind 2; it must be 0 or 1");
  expect("ab", [&](Bytes& b) {
    put_le32(b, stumps_at + 4 + 16, 0x7FFFFFFFu);  // a
    put_le32(b, stumps_at + 4 + 20, 1);            // b
  }, "a + b = 2147483648 overflows int32");
}

TEST_F(ModelFile, MissingOrUnreadableFileThrows) {
  EXPECT_LOAD_FAILS(file("absent.mbmodel"), "cannot open for reading");
  EXPECT_LOAD_FAILS(folder().string(), "not a regular file");
}

// ---- saving ----

TEST_F(ModelFile, SavingIntoAMissingFolderThrowsAndLeavesNothing) {
  const std::string path = file("no/such/folder/m.mbmodel");
  try {
    save_model(path, sample_model());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(folder_contents().empty());
}

TEST_F(ModelFile, InvalidModelIsRejectedBeforeAnyFileIsWritten) {
  Model model = sample_model();
  model.stumps[0].channel = 1000;
  EXPECT_THROW(save_model(file("bad.mbmodel"), model), std::invalid_argument);
  model = sample_model();
  model.codebooks[0].sigma = 0.0f;
  EXPECT_THROW(save_model(file("bad.mbmodel"), model), std::invalid_argument);
  EXPECT_TRUE(folder_contents().empty());
}

TEST_F(ModelFile, SavingAgainReplacesTheOldFile) {
  save_model(file("m.mbmodel"), sample_model());
  RandomModelParams p;
  p.stumps = 10;
  const Model newer = random_model(small_codebooks(), p);
  save_model(file("m.mbmodel"), newer);
  expect_identical(load_model(file("m.mbmodel")), newer);
  EXPECT_EQ(folder_contents(), std::vector<std::string>{"m.mbmodel"});
}

// ---- validate ----

TEST(ModelValidate, AcceptsTheSampleAndAnEmptyClassifier) {
  EXPECT_NO_THROW(validate(sample_model()));
  Model empty;
  empty.codebooks = small_codebooks();
  EXPECT_NO_THROW(validate(empty));
}

TEST(ModelValidate, CatchesEachProblem) {
  const auto expect = [](const std::string& name, const std::function<void(Model&)>& corrupt,
                         const std::string& problem) {
    SCOPED_TRACE(name);
    Model m = sample_model();
    corrupt(m);
    try {
      validate(m);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
  };
  expect("three codebooks", [](Model& m) { m.codebooks.pop_back(); }, "3 codebooks; expected exactly four");
  expect("five codebooks", [](Model& m) { m.codebooks.push_back(m.codebooks[0]); }, "5 codebooks");
  expect("repeated", [](Model& m) { m.codebooks[3] = m.codebooks[0]; }, "codebook 'sift' appears twice");
  expect("unknown", [](Model& m) { m.codebooks[2].descriptor = "lbp"; }, "codebook 'lbp' is not one of");
  expect("no words", [](Model& m) { m.codebooks[2].words = 0; }, "codebook 'selfsim' has 0 words");
  expect("sigma", [](Model& m) { m.codebooks[1].sigma = -1.0f; }, "model: save_codebooks: codebook 1 ('texton') has kernel sigma");
  expect("centre", [](Model& m) { m.codebooks[0].centres[3] = std::numeric_limits<float>::infinity(); },
         "non-finite centre value");
  expect("cell", [](Model& m) { m.cell = 0; }, "cell size 0 is below 1");
  expect("empty x", [](Model& m) { m.rectangles[1][0].x1 = m.rectangles[1][0].x0; }, "sift_words rectangle 0");
  expect("empty y", [](Model& m) { m.rectangles[4][2].y0 = 5; }, "texton_mean rectangle 2 [-1, 2) x [5, 2) is empty");
  expect("far", [](Model& m) { m.rectangles[0][1].x1 = kMaxRectangleCoordinate + 1; }, "has a corner beyond");
  expect("rectangle index", [](Model& m) { m.stumps[1].rectangle = 1; }, "stump 1 reads sift_words rectangle 1 of 1");
  expect("no rectangles", [](Model& m) { m.stumps[2].representation = Representation::ltp_words; },
         "stump 2 reads ltp_words rectangle 0 of 0");
  expect("word", [](Model& m) { m.stumps[0].channel = 6; }, "stump 0 reads texton_words channel 6 of 6");
  expect("response", [](Model& m) { m.stumps[3].channel = 17; }, "stump 3 reads texton_mean channel 17 of 17");
  expect("fine channel", [](Model& m) { m.fine = {false, 3, 3}; m.stumps[3].channel = 25; },
         "stump 3 reads texton_mean channel 25 of 25");
  expect("census window", [](Model& m) { m.fine = {true, 4, 3}; }, "model: fine channels' census: the window must be odd");
  expect("representation", [](Model& m) { m.stumps[4].representation = static_cast<Representation>(5); },
         "stump 4 has representation 5");
  expect("nan", [](Model& m) { m.stumps[2].theta = std::numeric_limits<float>::quiet_NaN(); },
         "stump 2 has a non-finite theta");
  expect("inf", [](Model& m) { m.stumps[2].theta = -std::numeric_limits<float>::infinity(); }, "non-finite theta");
  expect("a + b", [](Model& m) {
    m.stumps = {{Representation::texton_mean, 0, 0, 0.0f, std::numeric_limits<std::int32_t>::max(), 1}};
  }, "stump 0: a + b = 2147483648 overflows int32");
  expect("a + b low", [](Model& m) {
    m.stumps = {{Representation::texton_mean, 0, 0, 0.0f, std::numeric_limits<std::int32_t>::min(), -1}};
  }, "overflows int32");
  expect("total", [](Model& m) {
    // Each stump fine on its own (a + b = 0), together 2^31: the bound is strict.
    m.stumps.assign(2, {Representation::texton_mean, 0, 0, 0.0f, 1 << 29, -(1 << 29)});
  }, "stump 1: the sum of |a| + |b| over stumps 0..1 reaches 2147483648");
  // Just below the bound is accepted.
  Model ok = sample_model();
  ok.stumps.assign(2, {Representation::texton_mean, 0, 0, 0.0f, 1 << 29, -(1 << 29)});
  ok.stumps[1].b += 1;
  EXPECT_NO_THROW(validate(ok));
}

// ---- random models ----

std::vector<Codebook> random_test_codebooks() { return small_codebooks(9); }

TEST(ModelRandom, IsDeterministicForASeed) {
  RandomModelParams p;
  p.seed = 7;
  const Model a = random_model(random_test_codebooks(), p);
  const Model b = random_model(random_test_codebooks(), p);
  EXPECT_EQ(encode_model(a), encode_model(b));
  EXPECT_EQ(model_hash(a), model_hash(b));
  p.seed = 8;
  const Model c = random_model(random_test_codebooks(), p);
  EXPECT_NE(model_hash(a), model_hash(c));
  EXPECT_NE(encode_model(a), encode_model(c));
}

TEST(ModelRandom, IsTheSameOnEveryPlatform) {
  // Pinned values: a change here means the same seed now gives a different model.
  RandomModelParams p;
  p.seed = 12345;
  p.stumps = 50;
  p.rectangles_per_representation = 20;
  const Model m = random_model(random_test_codebooks(), p);
  const Stump& s = m.stumps[0];
  const box::BoxRect& r = m.rectangles[0][0];
  EXPECT_EQ(s.representation, Representation::selfsim_words);
  EXPECT_EQ(s.rectangle, 0u);
  EXPECT_EQ(s.channel, 0u);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(s.theta), 1056159332u);
  EXPECT_EQ(s.a, 64239);
  EXPECT_EQ(s.b, 54132);
  EXPECT_FALSE(s.absolute);
  EXPECT_TRUE(r.x0 == 0 && r.y0 == -6 && r.x1 == 6 && r.y1 == -3);
  EXPECT_EQ(model_hash(m), "78fa2d86e57204ad") << "first stump " << static_cast<int>(s.representation) << " " << s.rectangle
                                     << " " << s.channel << " " << std::bit_cast<std::uint32_t>(s.theta) << " " << s.a
                                     << " " << s.b << "; first rectangle " << r.x0 << " " << r.y0 << " " << r.x1
                                     << " " << r.y1;
}

TEST(ModelRandom, IsValidAndWithinTheDocumentedRanges) {
  RandomModelParams p;  // the paper's sizes: 5000 stumps, 200 rectangles per representation
  p.seed = 3;
  const auto books = random_test_codebooks();
  const Model m = random_model(books, p);
  EXPECT_NO_THROW(validate(m));
  EXPECT_EQ(m.cell, 4);
  ASSERT_EQ(m.stumps.size(), 5000u);
  EXPECT_NE(m.training_config.find("\"seed\": 3"), std::string::npos) << m.training_config;
  std::set<std::pair<int, int>> offsets, sizes;
  for (int r = 0; r < kRepresentations; ++r) {
    const bool bag = r < kBagsOfWords;
    const int max_offset = bag ? p.max_offset_cells : p.max_offset_pixels;
    const int max_size = bag ? p.max_size_cells : p.max_size_pixels;
    ASSERT_EQ(m.rectangles[static_cast<std::size_t>(r)].size(), 200u);
    for (const box::BoxRect& rect : m.rectangles[static_cast<std::size_t>(r)]) {
      EXPECT_GE(rect.x0, -max_offset);
      EXPECT_LE(rect.x0, max_offset);
      EXPECT_GE(rect.y0, -max_offset);
      EXPECT_LE(rect.y0, max_offset);
      EXPECT_GE(rect.x1 - rect.x0, 1);
      EXPECT_LE(rect.x1 - rect.x0, max_size);
      EXPECT_GE(rect.y1 - rect.y0, 1);
      EXPECT_LE(rect.y1 - rect.y0, max_size);
      if (bag) {
        offsets.insert({rect.x0, rect.y0});
        sizes.insert({rect.x1 - rect.x0, rect.y1 - rect.y0});
      }
    }
  }
  EXPECT_GT(offsets.size(), 150u);  // spread, not all centred
  EXPECT_GT(sizes.size(), 40u);
  std::array<int, kRepresentations> per_representation{};
  std::array<std::set<std::uint32_t>, kRepresentations> channels;
  std::int64_t magnitude = 0;
  float lowest_bag = 0, highest_bag = 0, lowest_mean = 0, highest_mean = 0;
  for (const Stump& s : m.stumps) {
    const auto r = static_cast<std::size_t>(s.representation);
    ++per_representation[r];
    channels[r].insert(s.channel);
    EXPECT_LE(std::abs(s.a), kStumpOne);
    EXPECT_LE(std::abs(s.b), kStumpOne);
    magnitude += std::abs(s.a) + std::abs(s.b);
    if (r < kBagsOfWords) {
      lowest_bag = std::min(lowest_bag, s.theta);
      highest_bag = std::max(highest_bag, s.theta);
    } else {
      lowest_mean = std::min(lowest_mean, s.theta);
      highest_mean = std::max(highest_mean, s.theta);
    }
  }
  for (int r = 0; r < kRepresentations; ++r) {
    EXPECT_GT(per_representation[static_cast<std::size_t>(r)], 850) << "representation " << r;
    EXPECT_LT(per_representation[static_cast<std::size_t>(r)], 1150) << "representation " << r;
    EXPECT_EQ(channels[static_cast<std::size_t>(r)].size(), channel_count(m, static_cast<Representation>(r)))
        << "every channel is drawn";
  }
  EXPECT_LT(magnitude, std::int64_t{1} << 31);
  EXPECT_GE(lowest_bag, -0.5f);
  EXPECT_LE(highest_bag, 0.5f);
  EXPECT_LT(lowest_bag, -0.45f);
  EXPECT_GT(highest_bag, 0.45f);
  EXPECT_GE(lowest_mean, -10.0f);
  EXPECT_LE(highest_mean, 10.0f);
  EXPECT_LT(lowest_mean, -9.0f);
  EXPECT_GT(highest_mean, 9.0f);
}

// Twice the rectangle's centre along one axis (an integer: lo + hi - 1 for [lo, hi)).
int doubled_centre(int lo, int hi) { return lo + hi - 1; }

TEST(ModelRandom, CentredPlacementIsSymmetricAboutThePixelAndCornerPlacementLeans) {
  RandomModelParams p;
  p.rectangles_per_representation = 4000;
  const auto mean_doubled_centre = [&](RandomModelParams::Placement placement, bool check_ranges) {
    p.placement = placement;
    codebook::SplitMix64 rng(5);
    const auto sets = random_rectangles(p, rng);
    double sum = 0;
    std::size_t count = 0;
    for (int r = 0; r < kRepresentations; ++r) {
      const bool bag = r < kBagsOfWords;
      const int max_offset = bag ? p.max_offset_cells : p.max_offset_pixels;
      const int max_size = bag ? p.max_size_cells : p.max_size_pixels;
      for (const box::BoxRect& rect : sets[static_cast<std::size_t>(r)]) {
        for (const auto& [lo, hi] : {std::pair{rect.x0, rect.x1}, std::pair{rect.y0, rect.y1}}) {
          EXPECT_GE(hi - lo, 1);
          EXPECT_LE(hi - lo, max_size);
          // A centred rectangle's centre lies within max_offset of the pixel, give or take
          // the half unit of an even side.
          if (check_ranges) {
            EXPECT_LE(std::abs(doubled_centre(lo, hi)), 2 * max_offset + 1);
          }
          sum += doubled_centre(lo, hi) / (2.0 * max_size);  // in units of the largest side
          ++count;
        }
      }
    }
    return sum / static_cast<double>(count);
  };
  // 40 000 centres: the mean of a symmetric draw is within a few hundredths of a side of
  // zero (its standard error is about 0.003 here); the corner draw's lies near +1/4.
  EXPECT_LT(std::abs(mean_doubled_centre(RandomModelParams::Placement::centred, true)), 0.03);
  EXPECT_GT(mean_doubled_centre(RandomModelParams::Placement::corner, false), 0.15);
}

TEST(ModelRandom, OctaveSizesDrawAsManySmallRectanglesAsLargeOnes) {
  RandomModelParams p;
  p.rectangles_per_representation = 4000;
  const auto sides = [&](RandomModelParams::Sizes draw) {
    p.sizes = draw;
    codebook::SplitMix64 rng(6);
    const auto sets = random_rectangles(p, rng);
    std::vector<int> out;
    for (const box::BoxRect& r : sets[static_cast<std::size_t>(Representation::texton_mean)]) {
      out.push_back(r.x1 - r.x0);
      out.push_back(r.y1 - r.y0);
    }
    return out;
  };
  const auto share_at_most = [](const std::vector<int>& v, int side) {
    return static_cast<double>(std::count_if(v.begin(), v.end(), [&](int s) { return s <= side; })) /
           static_cast<double>(v.size());
  };
  const std::vector<int> octaves = sides(RandomModelParams::Sizes::octaves);
  const std::vector<int> uniform = sides(RandomModelParams::Sizes::uniform);
  // max_size_pixels 24: octaves [1], [2, 3], [4, 7], [8, 15], [16, 24], a fifth each.
  ASSERT_EQ(p.max_size_pixels, 24);
  EXPECT_EQ(*std::min_element(octaves.begin(), octaves.end()), 1);
  EXPECT_EQ(*std::max_element(octaves.begin(), octaves.end()), 24);
  EXPECT_NEAR(share_at_most(octaves, 1), 0.2, 0.02);
  EXPECT_NEAR(share_at_most(octaves, 3), 0.4, 0.02);
  EXPECT_NEAR(share_at_most(octaves, 15), 0.8, 0.02);
  EXPECT_NEAR(share_at_most(uniform, 3), 3.0 / 24.0, 0.02);
}

TEST(ModelRandom, RectanglesAtThePixelAreCentredOnItAndLeaveOtherDrawsAlone) {
  RandomModelParams p;
  p.rectangles_per_representation = 400;
  p.sizes = RandomModelParams::Sizes::octaves;
  codebook::SplitMix64 before(9), after(9);
  const auto plain = random_rectangles(p, before);
  p.pixel_share = 0.0;
  const auto none = random_rectangles(p, after);
  for (int r = 0; r < kRepresentations; ++r) {
    const auto& a = plain[static_cast<std::size_t>(r)];
    const auto& b = none[static_cast<std::size_t>(r)];
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a[k].x0 == b[k].x0 && a[k].y1 == b[k].y1);
  }
  p.pixel_share = 0.5;
  codebook::SplitMix64 rng(9);
  const auto sets = random_rectangles(p, rng);
  std::size_t at_pixel = 0, ones = 0, total = 0;
  for (const auto& rects : sets)
    for (const box::BoxRect& rect : rects) {
      ++total;
      // Centred on the pixel: the doubled centre is 0, or +-1 for an even side.
      const bool centred = std::abs(doubled_centre(rect.x0, rect.x1)) <= 1 && std::abs(doubled_centre(rect.y0, rect.y1)) <= 1;
      at_pixel += centred ? 1 : 0;
      ones += centred && rect.x1 - rect.x0 == 1 && rect.y1 - rect.y0 == 1 && rect.x0 == 0 && rect.y0 == 0 ? 1 : 0;
    }
  // Half of 2000 at the pixel, plus the few random ones that land there by chance.
  EXPECT_NEAR(static_cast<double>(at_pixel) / static_cast<double>(total), 0.5, 0.06);
  EXPECT_GT(ones, 0u);  // octave sizes put 1 x 1 rectangles on the pixel itself
  p.pixel_share = 1.5;
  EXPECT_THROW(random_model(small_codebooks(), p), std::invalid_argument);
}

TEST(ModelRandom, ScalesStumpWeightsDownForManyStumps) {
  RandomModelParams p;
  p.stumps = 100000;  // 2 * 100000 * 65536 would exceed 2^31
  p.rectangles_per_representation = 4;
  const Model m = random_model(random_test_codebooks(), p);
  EXPECT_NO_THROW(validate(m));
  std::int32_t largest = 0;
  for (const Stump& s : m.stumps) largest = std::max({largest, std::abs(s.a), std::abs(s.b)});
  EXPECT_LE(largest, ((std::int64_t{1} << 31) - 1) / 200000);
  EXPECT_GT(largest, 10000);
}

TEST(ModelRandom, RejectsBadParametersAndCodebooks) {
  RandomModelParams p;
  p.stumps = -1;
  EXPECT_THROW(random_model(random_test_codebooks(), p), std::invalid_argument);
  p = {};
  p.rectangles_per_representation = 0;
  EXPECT_THROW(random_model(random_test_codebooks(), p), std::invalid_argument);
  p = {};
  p.max_size_pixels = 0;
  EXPECT_THROW(random_model(random_test_codebooks(), p), std::invalid_argument);
  p = {};
  auto books = random_test_codebooks();
  books.pop_back();
  EXPECT_THROW(random_model(books, p), std::invalid_argument);
  p.stumps = 0;
  EXPECT_EQ(random_model(random_test_codebooks(), p).stumps.size(), 0u);
}

// The two shipped stereo models load and carry the recipe docs/models.md gives for them,
// the KITTI one trained on pseudo-labels alone (its second round, labelled by the first).
TEST(ShippedModels, StereoModelsRecordTheirRecipes) {
  for (const auto& [name, stumps, data] :
       {std::tuple{"stereo-middlebury2006.mbmodel", 1000u, "middlebury2006_third at scale 1"},
        std::tuple{"stereo-kitti-selfsupervised.mbmodel", 500u,
                   "unlabelled ../shared/data/stereo/unlabelled pseudo-labelled by assets/stereo-kitti-selfsupervised.mbmodel "
                   "fused 0.75 with census 9x7 + SGM (P1 40, P2 480), pkr, top 50 %, d <= 191 at scale 1"}}) {
    SCOPED_TRACE(name);
    const Model model = load_model(std::string(MATCHBOOST_SOURCE_DIR) + "/assets/" + name);
    EXPECT_EQ(model.stumps.size(), stumps);
    EXPECT_EQ(features::fine_channels_text(model.fine), "lab+census9x7");
    EXPECT_NE(model.training_config.find(data), std::string::npos) << model.training_config;
  }
}

TEST(TrainingRecord, ReadsTheTaskTheScaleAndTheFlowRange) {
  Model model;
  model.training_config =
      "{\"trainer\":\"gentleboost\",\"task\":\"flow\",\"data\":\"a,b at scale 0.25, with second views\","
      "\"seed\":1,\"flow_range\":12,\"cell\":4}";
  TrainingRecord record = training_record(model);
  EXPECT_EQ(record.task, datasets::Task::flow);
  EXPECT_EQ(record.scale, 0.25);
  EXPECT_EQ(record.flow_range, 12);

  model.training_config = "{\"task\":\"stereo\",\"data\":\"x at scale 1\"}";  // no range recorded
  record = training_record(model);
  EXPECT_EQ(record.task, datasets::Task::stereo);
  EXPECT_EQ(record.scale, 1.0);
  EXPECT_FALSE(record.flow_range);

  // Nothing, or nothing readable, is no record: the commands' own defaults apply.
  for (const char* config : {"", "{\"generator\": \"random_model\", \"seed\": 7}",
                             "{\"task\":\"tennis\",\"data\":\"x at scale -2\",\"flow_range\":-1}",
                             "{\"data\":\"x at scale abc\",\"flow_range\":\"twelve\"}"}) {
    SCOPED_TRACE(config);
    model.training_config = config;
    record = training_record(model);
    EXPECT_FALSE(record.task);
    EXPECT_FALSE(record.scale);
    EXPECT_FALSE(record.flow_range);
  }
}

// The shipped flow models say they were trained at quarter size over a range of 12: what
// `flow`, `batch` and `eval` take by default. The paper-size one was trained on every
// flow training set.
TEST(ShippedModels, FlowModelsRecordTheirScaleRangeAndData) {
  for (const auto& [name, stumps, data] :
       {std::tuple{"flow-chairs-sintel-quarter.mbmodel", 500u, "flyingchairs,/work/shared/data/flow/train/sintel_final at scale 0.25"},
        std::tuple{"flow-chairs-sintel-middlebury.mbmodel", 5000u,
                   "flyingchairs,../shared/data/flow/train/sintel_final,../shared/data/flow/train/middlebury at scale 0.25"}}) {
    SCOPED_TRACE(name);
    const Model model = load_model(std::string(MATCHBOOST_SOURCE_DIR) + "/assets/" + name);
    EXPECT_EQ(model.stumps.size(), stumps);
    EXPECT_NE(model.training_config.find(data), std::string::npos) << model.training_config;
    const TrainingRecord record = training_record(model);
    EXPECT_EQ(record.task, datasets::Task::flow);
    EXPECT_EQ(record.scale, 0.25);
    EXPECT_EQ(record.flow_range, 12);
  }
}

}  // namespace
}  // namespace matchboost::model
