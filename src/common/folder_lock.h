#pragma once
/// \file
/// One owner per results folder: an advisory lock (flock) on `<dir>/.stablebc.lock`
/// that the kernel releases when the holder exits, even by kill -9, so a
/// crashed run never leaves a stale lock behind.
#include <string>

namespace stablebc {

class FolderLock {
 public:
  /// kExclusive: one owner (a whole reproduction). kShared: any number of
  /// co-owners that each write only their own files (the single-run jobs of a
  /// job list), none while an exclusive owner holds the folder.
  enum class Mode { kExclusive, kShared };
  /// Creates `dir` if needed and takes its lock, or throws InputError naming
  /// the holder ("results/x is in use by pid 1234 (stablebc reproduce)...").
  /// `what` describes this holder for the message another process would print.
  FolderLock(const std::string& dir, const std::string& what, Mode mode = Mode::kExclusive);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// The lock file's name inside a locked folder.
  static constexpr const char* kFileName = ".stablebc.lock";

 private:
  int fd_ = -1;
};

/// An exclusive advisory lock on `path` (created if needed), waited for:
/// serialises processes and threads that make the same file. Released on
/// destruction or when the process dies.
class FileLock {
 public:
  explicit FileLock(const std::string& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace stablebc
