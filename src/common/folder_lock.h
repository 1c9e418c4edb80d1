#pragma once
/// \file
/// One owner per results folder: an advisory lock (flock) on `<dir>/.stablebc.lock`
/// that the kernel releases when the holder exits, even by kill -9, so a
/// crashed run never leaves a stale lock behind.
#include <string>

namespace stablebc {

class FolderLock {
 public:
  /// Creates `dir` if needed and takes its lock, or throws InputError naming
  /// the holder ("results/x is in use by pid 1234 (stablebc reproduce)...").
  /// `what` describes this holder for the message another process would print.
  FolderLock(const std::string& dir, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// The lock file's name inside a locked folder.
  static constexpr const char* kFileName = ".stablebc.lock";

 private:
  int fd_ = -1;
};

}  // namespace stablebc
