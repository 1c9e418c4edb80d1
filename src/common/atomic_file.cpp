#include "stablebc/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <system_error>

#include "stablebc/common/error.h"

namespace stablebc {
namespace fs = std::filesystem;

void write_atomically(const std::string& path,
                      const std::function<void(const std::string& tmp_path)>& write) {
  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec))
    throw InputError(path + ": cannot write: it is a directory (give a file name)");
  if (target.has_parent_path()) ensure_directory(target.parent_path().string());
  // A per-call suffix keeps two writers of the same target from sharing a temp.
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd() % 1000000u);
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot write (" + why + ")");
  }
}

void write_bytes_atomically(const std::string& path, const std::string& bytes) {
  write_atomically(path, [&](const std::string& tmp) {
    // POSIX calls, so that the reason of a failure (a full disk, a file size
    // limit) is the errno of the call that failed.
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError(path + ": cannot open for writing (" + std::strerror(errno) + ")");
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = n < 0 ? std::strerror(errno) : "no progress";
        ::close(fd);
        throw InputError(path + ": write failed (" + why + ")");
      }
      done += static_cast<size_t>(n);
    }
    // fsync: a rename that survives a power cut must not point at lost data.
    int err = ::fsync(fd) != 0 ? errno : 0;
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) throw InputError(path + ": write failed (" + std::strerror(err) + ")");
  });
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_bytes_atomically(path, text);
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(path + ": read error");
  return text;
}

void ensure_directory(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory (" + ec.message() + ")");
}

}  // namespace stablebc
