#include "stablebc/common/zip_archive.h"

#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <string_view>
#include <system_error>

#include "stablebc/common/error.h"

namespace stablebc {
namespace {

// Zip record signatures and sizes (PKWARE APPNOTE 4.3).
constexpr uint32_t kLocalHeader = 0x04034b50;
constexpr uint32_t kCentralHeader = 0x02014b50;
constexpr uint32_t kEndOfCentral = 0x06054b50;
constexpr size_t kLocalHeaderSize = 30;
constexpr size_t kCentralHeaderSize = 46;
constexpr size_t kEndOfCentralSize = 22;
constexpr uint32_t kZip64End = 0x06064b50;
constexpr uint32_t kZip64Locator = 0x07064b50;
constexpr size_t kZip64LocatorSize = 20;
constexpr size_t kZip64EndMinSize = 56;

uint32_t read_u16(const std::string& b, size_t at) {
  return static_cast<uint8_t>(b[at]) | static_cast<uint32_t>(static_cast<uint8_t>(b[at + 1])) << 8;
}

uint32_t read_u32(const std::string& b, size_t at) { return read_u16(b, at) | read_u16(b, at + 2) << 16; }

uint64_t read_u64(const std::string& b, size_t at) {
  return read_u32(b, at) | static_cast<uint64_t>(read_u32(b, at + 4)) << 32;
}

// An entry name from the file as it may appear in a message.
std::string printable(const std::string& name) {
  std::string out;
  for (const char c : name.substr(0, 80)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

[[noreturn]] void corrupt(const std::string& name, const std::string& what) {
  throw InputError(name + ": is corrupted or truncated (" + what + ")");
}

// Raw deflate data (zip method 8) to its `size` bytes; false if it does not
// inflate to exactly that.
bool inflate_entry(std::string_view in, uint64_t size, std::string& out) {
  // Deflate expands by at most 1032:1, so a larger claimed size is a lie that
  // would only make us allocate it.
  if (size > 1032 * static_cast<uint64_t>(in.size()) + 64) return false;
  out.assign(static_cast<size_t>(size), '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) return false;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&z, Z_FINISH);
  const bool ok = rc == Z_STREAM_END && z.total_out == size;
  inflateEnd(&z);
  return ok;
}

}  // namespace

void verify_zip_bytes(const std::string& b, const std::string& name) {
  if (b.size() < kEndOfCentralSize || read_u32(b, 0) != kLocalHeader)
    throw InputError(name + ": not a zip archive (a policy, checkpoint or autoencoder file "
                            "written by stablebc or torch)");
  // The end-of-central-directory record, searched from the end (a comment may follow it).
  size_t eocd = std::string::npos;
  const size_t lowest = b.size() > kEndOfCentralSize + 65535 ? b.size() - kEndOfCentralSize - 65535 : 0;
  for (size_t at = b.size() - kEndOfCentralSize + 1; at-- > lowest;) {
    if (read_u32(b, at) == kEndOfCentral) {
      eocd = at;
      break;
    }
  }
  if (eocd == std::string::npos) corrupt(name, "no end of central directory");
  const uint32_t entries = read_u16(b, eocd + 10);
  const uint64_t dir_size = read_u32(b, eocd + 12), dir_offset = read_u32(b, eocd + 16);
  if (entries == 0xFFFF || dir_offset == 0xFFFFFFFFu) corrupt(name, "zip64 archives are not checked");
  // One consistent end: the directory right before the end record, the
  // comment right after it, at least one entry. Otherwise a stray "PK\5\6" in
  // the data could pose as an empty directory and hide every entry from this
  // check while LibTorch's reader found the real one (found by fuzzing).
  // LibTorch's writer puts a zip64 end record and its locator between the two.
  const uint64_t dir_end = dir_offset + dir_size;
  bool adjacent = dir_end == eocd;
  if (!adjacent && eocd >= kZip64LocatorSize && dir_end + kZip64EndMinSize <= eocd &&
      read_u32(b, eocd - kZip64LocatorSize) == kZip64Locator && read_u32(b, dir_end) == kZip64End) {
    const uint64_t record_offset = read_u64(b, eocd - kZip64LocatorSize + 8);
    const uint64_t record_size = read_u64(b, dir_end + 4);
    adjacent = record_offset == dir_end && dir_end + 12 + record_size == eocd - kZip64LocatorSize;
  }
  if (entries == 0 || !adjacent || eocd + kEndOfCentralSize + read_u16(b, eocd + 20) != b.size())
    corrupt(name, "the end of central directory does not match the file");

  // TorchScript's classes: those the archive's code and pickles name, and those it has code for.
  // A class named but without its code (one entry renamed: a name is not
  // under the CRC) made LibTorch's type parser terminate the process (found by fuzzing).
  std::set<std::string> names, classes_named, classes_present;
  const std::string prefix = "__torch__.___torch_mangle_", code_dir = "/code/__torch__/___torch_mangle_";
  size_t at = dir_offset;
  for (uint32_t e = 0; e < entries; ++e) {
    if (at + kCentralHeaderSize > eocd || read_u32(b, at) != kCentralHeader)
      corrupt(name, "central directory entry " + std::to_string(e + 1) + " is damaged");
    const uint32_t method = read_u16(b, at + 10);
    const uint32_t crc = read_u32(b, at + 16);
    const uint64_t csize = read_u32(b, at + 20), usize = read_u32(b, at + 24);
    const size_t name_len = read_u16(b, at + 28), extra_len = read_u16(b, at + 30),
                 comment_len = read_u16(b, at + 32);
    const uint64_t local = read_u32(b, at + 42);
    // A directory entry (MS-DOS attribute 0x10) reads as empty in miniz, so a
    // flipped attribute bit would hand LibTorch an empty file (found by fuzzing).
    const bool directory = (read_u32(b, at + 38) & 0x10u) != 0;
    if (at + kCentralHeaderSize + name_len > eocd) corrupt(name, "entry name out of bounds");
    const size_t at_name = at + kCentralHeaderSize;
    const std::string entry = printable(b.substr(at_name, name_len));
    at += kCentralHeaderSize + name_len + extra_len + comment_len;
    if (directory || (!entry.empty() && entry.back() == '/'))
      corrupt(name, "entry '" + entry + "' is marked as a directory");

    if (local + kLocalHeaderSize > b.size() || read_u32(b, local) != kLocalHeader)
      corrupt(name, "entry '" + entry + "' has no local header");
    // The local header must name the same entry: LibTorch finds entries by the
    // central directory's name but reads the local one, and a mismatch (one
    // mutated byte, found by fuzzing) made it terminate inside its unpickler.
    const size_t local_name_len = read_u16(b, local + 26);
    if (local + kLocalHeaderSize + local_name_len > b.size() || local_name_len != name_len ||
        b.compare(local + kLocalHeaderSize, name_len, b, at_name, name_len) != 0)
      corrupt(name, "entry '" + entry + "' is named differently in its local header");
    const uint64_t data = local + kLocalHeaderSize + local_name_len + read_u16(b, local + 28);
    if (data + csize > b.size()) corrupt(name, "entry '" + entry + "' extends past the end of the file");
    const std::string_view stored = std::string_view(b).substr(data, csize);
    std::string inflated;
    if (method == 0) {
      if (csize != usize) corrupt(name, "entry '" + entry + "' has inconsistent sizes");
    } else if (method == 8) {
      if (!inflate_entry(stored, usize, inflated))
        corrupt(name, "entry '" + entry + "' does not decompress");
    } else {
      corrupt(name, "entry '" + entry + "' uses compression method " + std::to_string(method));
    }
    const std::string_view bytes = method == 0 ? stored : std::string_view(inflated);
    if (::crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())) != crc)
      corrupt(name, "entry '" + entry + "' fails its CRC-32 check");
    if (!names.insert(entry).second) corrupt(name, "two entries are named '" + entry + "'");
    const size_t in_code = entry.find(code_dir);
    if (in_code != std::string::npos && entry.size() > 3 && entry.compare(entry.size() - 3, 3, ".py") == 0)
      classes_present.insert(entry.substr(in_code + code_dir.size(), entry.size() - 3 - in_code - code_dir.size()));
    for (size_t p = bytes.find(prefix); p != std::string_view::npos; p = bytes.find(prefix, p + 1)) {
      size_t end = p + prefix.size();
      while (end < bytes.size() && bytes[end] >= '0' && bytes[end] <= '9') ++end;
      if (end > p + prefix.size()) classes_named.insert(std::string(bytes.substr(p + prefix.size(), end - p - prefix.size())));
    }
  }
  for (const auto& c : classes_named)
    if (!classes_present.count(c)) corrupt(name, "it names TorchScript class ___torch_mangle_" + c + " but has no code for it");
}

std::string read_verified_archive(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file (does it exist?)");
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(path + ": cannot read file");
  verify_zip_bytes(bytes, path);
  return bytes;
}

void verify_zip_archive(const std::string& path) { read_verified_archive(path); }

}  // namespace stablebc
