#include "stablebc/common/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

#include "stablebc/common/error.h"

namespace stablebc {
namespace fs = std::filesystem;

void write_atomically(const std::string& path,
                      const std::function<void(const std::string& tmp_path)>& write) {
  const fs::path target(path);
  if (target.has_parent_path()) ensure_directory(target.parent_path().string());
  // A per-call suffix keeps two writers of the same target from sharing a temp.
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd() % 1000000u);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot write (" + ec.message() + ")");
  }
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path + ": cannot open for writing");
    out << text;
    out.close();
    if (!out) throw InputError(path + ": write failed");
  });
}

void ensure_directory(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory (" + ec.message() + ")");
}

}  // namespace stablebc
