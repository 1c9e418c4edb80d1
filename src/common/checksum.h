#pragma once
/// \file
/// The content hash of the files the project writes and later trusts as text
/// (run records); zip archives carry zlib's CRC-32 (common/zip_archive.h).
#include <cstdint>
#include <string>
#include <string_view>

namespace stablebc {

/// FNV-1a 64-bit hash of `data` as 16 hexadecimal digits.
std::string content_hash(std::string_view data);

}  // namespace stablebc
