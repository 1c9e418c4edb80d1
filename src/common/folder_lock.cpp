#include "stablebc/common/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc {

FolderLock::FolderLock(const std::string& dir, const std::string& what, Mode mode) {
  ensure_directory(dir);
  const std::string path = dir + "/" + kFileName;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path + ": cannot create lock file (" + std::strerror(errno) + ")");
  if (::flock(fd_, (mode == Mode::kExclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    const int err = errno;
    char holder[256] = {0};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK)
      throw InputError(path + ": cannot lock (" + std::strerror(err) + ")");
    std::string who = n > 0 ? std::string(holder, static_cast<size_t>(n)) : "another process";
    while (!who.empty() && (who.back() == '\n' || who.back() == '\r')) who.pop_back();
    throw InputError(dir + " is in use by " + who +
                     "; wait for it to finish or choose another --out");
  }
  // The holder's description, for the message of whoever comes second (of
  // shared holders, the latest).
  const std::string me = "pid " + std::to_string(::getpid()) + " (" + what + ")\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) < 0) {
    // The lock itself holds; only the description is missing.
  }
}

FileLock::FileLock(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path + ": cannot create lock file (" + std::strerror(errno) + ")");
  while (::flock(fd_, LOCK_EX) != 0) {
    if (errno == EINTR) continue;
    const int err = errno;
    ::close(fd_);
    throw InputError(path + ": cannot lock (" + std::strerror(err) + ")");
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

FolderLock::~FolderLock() {
  // The file stays: unlinking it would let a third process lock a new file
  // while a second still waits on the old one.
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace stablebc
