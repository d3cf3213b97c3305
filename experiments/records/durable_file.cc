#include "experiments/records/durable_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace sightline {
namespace {

// A new or renamed entry is durable only once its directory is on disk too.
void fsync_parent_directory(const std::filesystem::path& path) {
  const std::string dir = path.has_parent_path() ? path.parent_path().string() : ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::string tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(concat(path.string(), ": cannot write (", std::strerror(errno), ")"));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError(concat(path.string(), ": write failed (", std::strerror(err), ")"));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(concat(path.string(), ": write failed (", std::strerror(err), ")"));
  }
  fsync_parent_directory(path);  // the rename is durable only once the directory entry is on disk too
}

DurableAppender::DurableAppender(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(concat(path.string(), ": cannot open for appending (", std::strerror(errno), ")"));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    if (err == EWOULDBLOCK)
      throw InputError(concat(path.string(), ": another sweep is writing this file (wait for it, or use another --out)"));
    throw InputError(concat(path.string(), ": cannot lock (", std::strerror(err), ")"));
  }
  fsync_parent_directory(path);
}

DurableAppender::~DurableAppender() { ::close(fd_); }

void DurableAppender::append(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string data = line + "\n";
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw IoError(concat(path_.string(), ": write failed: ", std::strerror(errno)));
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) throw IoError(concat(path_.string(), ": fsync failed: ", std::strerror(errno)));
}

}  // namespace sightline
