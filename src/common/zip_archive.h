#pragma once
/// \file
/// Integrity of the zip archives LibTorch writes (TorchScript policies,
/// checkpoints, autoencoders). LibTorch 1.13 does not compare the stored CRC-32
/// of an entry with its data when it loads one, so a flipped bit in a weight
/// would load silently; this check runs first.
#include <string>

namespace stablebc {

/// Reads `path` and checks that it is a complete zip archive whose every
/// entry matches its CRC-32. Throws InputError naming the file and the first
/// entry at fault ("... is corrupted: entry 'policy/data/3' fails its CRC-32
/// check"), or saying that it is not a zip archive at all.
void verify_zip_archive(const std::string& path);

/// The file's bytes after verify_zip_archive's checks, for loading from memory.
std::string read_verified_archive(const std::string& path);

/// The same check on the bytes of an archive; `name` is used in messages.
void verify_zip_bytes(const std::string& bytes, const std::string& name);

}  // namespace stablebc
