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

/// Creates `dir` and its parents; throws InputError naming `dir` on failure.
void ensure_directory(const std::string& dir);

}  // namespace stablebc
