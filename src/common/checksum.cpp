#include "stablebc/common/checksum.h"

#include <cstdio>

namespace stablebc {

std::string content_hash(std::string_view data) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (const char ch : data) {
    h ^= static_cast<uint8_t>(ch);
    h *= 1099511628211ull;  // FNV prime
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace stablebc
