#pragma once
/// \file
/// Results are written to a temporary file beside the target and renamed into
/// place, so an interrupted run never leaves a half-written file behind.
#include <functional>
#include <string>

namespace stablebc {

/// Calls `write(tmp_path)` to fill a temporary file, then renames it to `path`.
/// The temporary file is removed if `write` throws.
void write_atomically(const std::string& path,
                      const std::function<void(const std::string& tmp_path)>& write);

/// Writes `bytes` to `path` atomically and durably (fsync before the rename).
/// A failure (a full disk, a directory at `path`) throws InputError naming
/// `path` and the reason, and leaves neither the target nor a temporary behind.
void write_bytes_atomically(const std::string& path, const std::string& bytes);

/// Writes `text` to `path` atomically.
void write_text_atomically(const std::string& path, const std::string& text);

/// The whole of a text file; InputError naming `path` when it cannot be read
/// (missing, a directory, unreadable).
std::string read_text_file(const std::string& path);

/// A file that exists only while it is being made (a temporary), registered
/// for as long as this object lives so that a SIGTERM or SIGINT removes it
/// (remove_temporaries_on_signal). write_atomically registers its own.
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& path);
  ~TemporaryFile();  ///< unregisters it; removing it is the owner's work
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

 private:
  int slot_ = -1;  ///< -1: not registered (the table was full or the path too long)
};

/// Handlers for SIGTERM and SIGINT that remove every registered temporary and
/// then end the process as the signal would have; a signal the process was
/// started ignoring stays ignored. The command line installs them.
void remove_temporaries_on_signal();

/// Removes what interrupted writes left in `dir` and below it (kill -9 gives
/// no chance to clean up): files named `<name>.tmp<digits>`, with the
/// suffixes the writers add to theirs (`.gp`, `.log`). Only for a folder the
/// caller holds alone (its exclusive lock). Returns how many files it removed.
size_t sweep_temporaries(const std::string& dir);

/// Creates `dir` and its parents; throws InputError naming `dir` on failure.
void ensure_directory(const std::string& dir);

}  // namespace stablebc
