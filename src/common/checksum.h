#pragma once
/// \file
/// Checksums for the files the project writes and later trusts: CRC-32 (the
/// zip archives of policies and checkpoints) and a 64-bit content hash (run
/// records).
#include <cstdint>
#include <string>
#include <string_view>

namespace stablebc {

/// CRC-32 (IEEE 802.3, as zip uses it) of `data`.
uint32_t crc32(std::string_view data);

/// FNV-1a 64-bit hash of `data` as 16 hexadecimal digits.
std::string content_hash(std::string_view data);

}  // namespace stablebc
