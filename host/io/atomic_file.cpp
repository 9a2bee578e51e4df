#include "host/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace matchboost::io {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw std::runtime_error(path + ": " + what + ": " + std::strerror(error));
}

// A name in the target's folder that no other writer (thread or process) uses: a
// hidden file named after the target, this process and a per-process counter.
std::string temporary_name(const std::filesystem::path& target, unsigned attempt) {
  static std::atomic<unsigned long long> counter{0};
  std::string name = temporary_file_prefix(target.filename().string());
  name += std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1)) + "." +
          std::to_string(attempt);
  return (target.parent_path() / name).string();
}

}  // namespace

std::string temporary_file_prefix(const std::string& target_file_name) {
  // Built by appending: GCC 12 misreports `"." + std::string` as an overlapping memcpy.
  std::string prefix(".");
  prefix += target_file_name;
  prefix += ".tmp.";
  return prefix;
}

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  const std::filesystem::path target(path_);
  if (target.filename().empty()) throw std::runtime_error(path_ + ": not a file name");
  for (unsigned attempt = 0; fd_ < 0; ++attempt) {
    temporary_ = temporary_name(target, attempt);
    fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && (errno != EEXIST || attempt == 100))
      fail(path_, "cannot create a temporary file in its folder", errno);
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) abandon();
}

void AtomicFileWriter::abandon() noexcept {
  if (committed_ || temporary_.empty()) return;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temporary_.c_str());
  temporary_.clear();
}

void AtomicFileWriter::write(std::span<const unsigned char> bytes) {
  if (fd_ < 0) throw std::logic_error(path_ + ": write after commit() or abandon()");
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path_, "write failed", errno);
    }
    bytes = bytes.subspan(static_cast<std::size_t>(n));
  }
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw std::logic_error(path_ + ": commit() after commit(), abandon() or a failed commit()");
  // The data must be on disk before the rename makes it visible under `path`, or a
  // crash could leave `path` naming an empty file.
  if (::fsync(fd_) != 0) fail(path_, "fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(path_, "close failed", errno);
  if (::rename(temporary_.c_str(), path_.c_str()) != 0)
    fail(path_, "cannot rename the temporary file into place", errno);
  committed_ = true;
  // Make the rename itself durable; best effort, the file is complete either way.
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  const std::string folder = parent.empty() ? "." : parent.string();
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void write_file_atomically(const std::string& path, std::span<const unsigned char> bytes) {
  AtomicFileWriter file(path);
  file.write(bytes);
  file.commit();
}

std::string read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open for reading", errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0) fail(path, "cannot stat", errno);
  if (!S_ISREG(info.st_mode)) throw std::runtime_error(path + ": not a regular file");
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(info.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "read failed", errno);
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  return bytes;
}

}  // namespace matchboost::io
