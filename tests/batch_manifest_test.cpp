// Batch runs in-process: the manifest reader, shard selection (--shard and the job
// engines' environment variables) and the completion record a rerun trusts.

#include "host/batch/completion.hpp"
#include "host/batch/manifest.hpp"
#include "host/batch/shard.hpp"
#include "host/io/atomic_file.hpp"
#include "temp_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace matchboost::batch {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& text) {
  try {
    parse_manifest(text, "/data", "m.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(BatchManifest, ReadsPairsNamesCommentsAndQuotes) {
  const std::vector<ManifestPair> pairs = parse_manifest(
      "# scene list\n"
      "\n"
      "Baby1/view1.png Baby1/view5.png\n"
      "  a.png\t/abs/b.png   first   # trailing comment\n"
      "\"with space/l.png\" \"r \\\"q\\\".png\" spaced\r\n",
      "/data", "m.txt");
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].line, 3);
  EXPECT_EQ(pairs[0].first_path, "/data/Baby1/view1.png");
  EXPECT_EQ(pairs[0].second_path, "/data/Baby1/view5.png");
  EXPECT_EQ(pairs[0].name, "Baby1_view1");  // from the first path as written
  EXPECT_EQ(pairs[1].line, 4);
  EXPECT_EQ(pairs[1].second_path, "/abs/b.png");  // absolute paths stay as they are
  EXPECT_EQ(pairs[1].name, "first");
  EXPECT_EQ(pairs[2].first_path, "/data/with space/l.png");
  EXPECT_EQ(pairs[2].second_path, "/data/r \"q\".png");
  EXPECT_EQ(pairs[2].name, "spaced");
}

TEST(BatchManifest, ErrorsNameTheLineAndTheReason) {
  EXPECT_EQ(error_of("a.png b.png\nlonely.png\n"), "m.txt:2: expected FIRST SECOND [NAME], found one field 'lonely.png'");
  EXPECT_NE(error_of("a b c d\n").find("m.txt:1: expected FIRST SECOND [NAME], found 4 fields"), std::string::npos);
  EXPECT_EQ(error_of("\"a.png b.png\n"), "m.txt:1: unterminated quote");
  EXPECT_EQ(error_of("a.png b.png x\nc.png d.png x\n"),
            "m.txt:2: the name 'x' is already used on line 1 (two pairs would share an output folder)");
  EXPECT_EQ(error_of("a.png b.png ..\n"), "m.txt:1: the pair's name '..' is not a folder name");
  EXPECT_EQ(error_of("# nothing\n\n"), "m.txt: the manifest lists no pair");
  EXPECT_EQ(error_of("d/a.png b.png\nd_a.png c.png\n"),
            "m.txt:2: the name 'd_a' is already used on line 1 (two pairs would share an output folder)");
}

TEST(BatchManifest, ReadsRelativePathsAgainstTheManifestsFolder) {
  testing::TempFolder folder("manifest");
  std::ofstream(folder.file("pairs.txt")) << "l.png r.png\n";
  const std::vector<ManifestPair> pairs = read_manifest(folder.file("pairs.txt"));
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].first_path, folder.file("l.png"));
  EXPECT_THROW(read_manifest(folder.file("absent.txt")), std::runtime_error);
}

Environment fake(std::map<std::string, std::string> variables) {
  return [variables = std::move(variables)](const char* name) -> const char* {
    const auto it = variables.find(name);
    return it == variables.end() ? nullptr : it->second.c_str();
  };
}

TEST(BatchShard, ShardsTogetherTakeEveryPairExactlyOnce) {
  for (int n : {1, 2, 3, 7}) {
    std::vector<int> takers(20, 0);
    for (int k = 0; k < n; ++k) {
      const Shard shard = parse_shard(std::to_string(k) + "/" + std::to_string(n));
      for (std::size_t i = 0; i < takers.size(); ++i) takers[i] += shard.takes(i);
    }
    for (std::size_t i = 0; i < takers.size(); ++i) EXPECT_EQ(takers[i], 1) << "pair " << i << " of shards /" << n;
  }
  EXPECT_TRUE(parse_shard("1/3").takes(4));
  EXPECT_FALSE(parse_shard("1/3").takes(5));
}

TEST(BatchShard, RejectsMalformedShards) {
  for (const char* bad : {"", "1", "3/3", "-1/3", "1/0", "a/b", "1/3x", "1//3"})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
}

TEST(BatchShard, ReadsSlurmArraysWithTheirOffsetAndStep) {
  const Environment none = fake({});
  EXPECT_EQ(resolve_shard("", std::nullopt, none).label(), "0/1");
  // --array=0-2
  EXPECT_EQ(resolve_shard("", std::nullopt, fake({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "3"}}))
                .label(),
            "2/3");
  // --array=1-19: the first task is index 1, shard 0
  const Shard slurm = resolve_shard(
      "", std::nullopt,
      fake({{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "19"}, {"SLURM_ARRAY_TASK_MIN", "1"}}));
  EXPECT_EQ(slurm.label(), "0/19");
  EXPECT_EQ(slurm.source, "slurm");
  // --array=1-7:2 is 1, 3, 5, 7: task 5 is shard 2 of 4
  const std::map<std::string, std::string> stepped{{"SLURM_ARRAY_TASK_ID", "5"},
                                                   {"SLURM_ARRAY_TASK_COUNT", "4"},
                                                   {"SLURM_ARRAY_TASK_MIN", "1"},
                                                   {"SLURM_ARRAY_TASK_STEP", "2"}};
  EXPECT_EQ(resolve_shard("", std::nullopt, fake(stepped)).label(), "2/4");
  // --shard wins over the environment
  EXPECT_EQ(resolve_shard("0/2", std::nullopt, fake(stepped)).label(), "0/2");
  // --array=1,2,9: not one evenly spaced range
  EXPECT_THROW(resolve_shard("", std::nullopt,
                             fake({{"SLURM_ARRAY_TASK_ID", "9"},
                                   {"SLURM_ARRAY_TASK_COUNT", "3"},
                                   {"SLURM_ARRAY_TASK_MIN", "1"},
                                   {"SLURM_ARRAY_TASK_STEP", "1"}})),
               std::invalid_argument);
  EXPECT_THROW(resolve_shard("", std::nullopt, fake({{"SLURM_ARRAY_TASK_ID", "x"}, {"SLURM_ARRAY_TASK_COUNT", "3"}})),
               std::invalid_argument);
  EXPECT_THROW(resolve_shard("", std::nullopt, fake({{"SLURM_ARRAY_TASK_ID", "1"}})), std::invalid_argument);
}

TEST(BatchShard, ReadsKubernetesIndexedJobsWithTheirCount) {
  const Environment pod = fake({{"JOB_COMPLETION_INDEX", "4"}});
  const Shard shard = resolve_shard("", 5, pod);
  EXPECT_EQ(shard.label(), "4/5");
  EXPECT_EQ(shard.source, "kubernetes");
  EXPECT_THROW(resolve_shard("", std::nullopt, pod), std::invalid_argument);  // the count is not exported
  EXPECT_THROW(resolve_shard("", 4, pod), std::invalid_argument);             // index outside the count
  EXPECT_THROW(resolve_shard("", 4, fake({})), std::invalid_argument);        // --shard-count alone
}

class BatchCompletion : public testing::TempFolderTest {
 protected:
  void write(const std::string& name, const std::string& text) const { std::ofstream(file(name)) << text; }
  const std::vector<std::string> files_{"a.bin", "b.bin"};
  const std::string settings_ = "{\"mode\":\"stereo\"}";
};

TEST_F(BatchCompletion, APairIsDoneOnlyWithItsRecordItsSettingsAndUnchangedFiles) {
  write("a.bin", "first");
  write("b.bin", "second");
  const std::string folder = this->folder().string();
  EXPECT_EQ(why_not_done(folder, "p", settings_, files_), "no completion record");
  const std::vector<FileChecksum> sums = write_completion_record(folder, "p", settings_, files_);
  ASSERT_EQ(sums.size(), 2u);
  EXPECT_EQ(sums[0].bytes, 5u);
  EXPECT_EQ(why_not_done(folder, "p", settings_, files_), "");
  EXPECT_EQ(why_not_done(folder, "p", "{\"mode\":\"flow\"}", files_), "its settings differ");
  write("b.bin", "sec0nd");  // same size, other bytes
  EXPECT_EQ(why_not_done(folder, "p", settings_, files_), "a file differs from its recorded checksum");
  fs::remove(file("b.bin"));
  EXPECT_EQ(why_not_done(folder, "p", settings_, files_), "b.bin is missing");
}

TEST_F(BatchCompletion, ClearingRemovesOutputsRecordAndTemporariesOnly) {
  write("a.bin", "x");
  write(kCompletionRecordName, "{}");
  write(io::temporary_file_prefix("a.bin") + "123.0.0", "partial");
  write(io::temporary_file_prefix(kCompletionRecordName) + "9.1.0", "partial");
  write("notes.txt", "the user's");
  clear_pair_folder(folder().string(), files_);
  EXPECT_EQ(folder_contents(), std::vector<std::string>{"notes.txt"});
  clear_pair_folder(file("absent"), files_);  // nothing to clear
}

}  // namespace
}  // namespace matchboost::batch
