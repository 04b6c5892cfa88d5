#include "sim/checked_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

namespace explore {
namespace {

[[noreturn]] void fail(const std::string& path, const char* what, int err) {
  throw FileWriteError(path + ": " + what + ": " + std::strerror(err));
}

// write() until done; false with errno set on a failure (a short write with no
// error, as a full disk gives, reports ENOSPC).
bool writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, data, n);
    if (k < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (k == 0) {
      errno = ENOSPC;
      return false;
    }
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

}  // namespace

AppendFile::AppendFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(path_, "cannot open for writing", errno);
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::write(const std::string& record) {
  if (fd_ < 0) throw FileWriteError(path_ + ": write after close or after a failed write");
  if (!writeAll(fd_, record.data(), record.size())) {
    const int err = errno;
    // Keep the file valid up to the last whole record; stop writing to it.
    if (::ftruncate(fd_, size_) == 0) (void)::lseek(fd_, size_, SEEK_SET);
    ::close(fd_);
    fd_ = -1;
    fail(path_, "write failed", err);
  }
  size_ += static_cast<off_t>(record.size());
}

void AppendFile::close() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(path_, "close failed", errno);
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(tmp, "cannot open for writing", errno);
  if (!writeAll(fd, bytes.data(), bytes.size())) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, "write failed", err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "close failed", err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "rename failed", err);
  }
}

}  // namespace explore
