#pragma once
// Files written with every write, flush and close checked: a failure throws
// FileWriteError naming the file and the OS's reason (strerror), so that a full
// disk or a file-size limit ends a run as an error instead of leaving damaged files.
#include <stdexcept>
#include <string>

#include <sys/types.h>

namespace explore {

class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An append-only file of whole records (CSV rows): each write is all or nothing; a
// short or failed write is cut back to the last whole record, so the file stays
// valid up to it. Unbuffered: a record is in the kernel (and survives SIGKILL) once
// write() returns.
class AppendFile {
 public:
  explicit AppendFile(const std::string& path);  // created or truncated
  ~AppendFile();                                   // closes; errors are for close()
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  void write(const std::string& record);
  void close();  // idempotent; throws when the OS reports an error
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  off_t size_ = 0;  // bytes of whole records so far
};

// Writes `bytes` to `path` through a temporary file in the same directory
// (path + ".tmp"), renamed over `path` only when complete: the file is whole or absent.
void writeFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace explore
