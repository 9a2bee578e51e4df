#pragma once
// Files that appear complete or not at all: written to a temporary file in the target's
// folder, flushed to disk, then renamed over the target, so a reader (or a crash) never
// sees a half-written file under the final name.

#include <span>
#include <string>

namespace matchboost::io {

// Streams a file into place. The temporary file is created by the constructor; commit()
// flushes it (fsync), renames it over `path` and fsyncs the folder. Destroying the
// writer without a successful commit() removes the temporary file, so an exception
// anywhere between construction and commit leaves the folder as it was.
//
// Errors throw std::runtime_error "<path>: <what failed>: <strerror>".
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::span<const unsigned char> bytes);
  void commit();
  // Removes the temporary file now (the destructor would do it later); write() and
  // commit() are errors afterwards.
  void abandon() noexcept;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temporary_;
  int fd_ = -1;
  bool committed_ = false;
};

// Every temporary file a writer of a file named `target_file_name` creates (in the
// target's folder) has a name starting with this prefix: what a crash between creation
// and commit() leaves behind, for a rerun to clean up.
std::string temporary_file_prefix(const std::string& target_file_name);

// Writes `bytes` to `path` with an AtomicFileWriter.
void write_file_atomically(const std::string& path, std::span<const unsigned char> bytes);

// Reads a whole regular file; throws std::runtime_error naming `path` if it cannot.
std::string read_file(const std::string& path);

}  // namespace matchboost::io
