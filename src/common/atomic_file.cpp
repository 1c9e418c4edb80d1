#include "stablebc/common/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <regex>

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

namespace {

// The temporaries alive now, readable from a signal handler: fixed slots, each
// claimed by an atomic flag after its path is in place.
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 registered, 3 being removed by the handler
  char path[4096];
};
std::array<Slot, 128> g_slots;

extern "C" void remove_temporaries_and_die(int sig) {
  // Each registered slot is taken (2 -> 3) before its path is read, so that no
  // thread can free and refill it meanwhile; it is never given back.
  for (auto& slot : g_slots) {
    int registered = 2;
    if (slot.state.compare_exchange_strong(registered, 3, std::memory_order_acq_rel)) ::unlink(slot.path);
  }
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

}  // namespace

TemporaryFile::TemporaryFile(const std::string& path) {
  if (path.size() >= sizeof(Slot::path)) return;
  for (size_t i = 0; i < g_slots.size(); ++i) {
    int free = 0;
    if (!g_slots[i].state.compare_exchange_strong(free, 1, std::memory_order_acq_rel)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(2, std::memory_order_release);
    slot_ = static_cast<int>(i);
    return;
  }
}

TemporaryFile::~TemporaryFile() {
  if (slot_ < 0) return;
  int registered = 2;  // not if the handler has taken it (3): the process is ending
  g_slots[static_cast<size_t>(slot_)].state.compare_exchange_strong(registered, 0, std::memory_order_acq_rel);
}

void remove_temporaries_on_signal() {
  struct sigaction sa {};
  sa.sa_handler = remove_temporaries_and_die;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGTERM, SIGINT}) {
    struct sigaction old {};
    // A signal the parent ignores (a background job's SIGINT, `trap '' INT`) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
}

size_t sweep_temporaries(const std::string& dir) {
  static const std::regex leftover(R"(.+\.tmp[0-9]+(\.gp|\.log|\.gp\.tmp[0-9]+)?)");
  std::error_code ec, e2;
  size_t removed = 0;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
       !ec && it != end; it.increment(ec))
    if (it->is_regular_file(e2) && std::regex_match(it->path().filename().string(), leftover) &&
        fs::remove(it->path(), e2))
      ++removed;
  return removed;
}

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
  const TemporaryFile registered(tmp);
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
  // A regular file is read at its size in one go: growing the string as it
  // reads would hold up to three times a large file at once.
  std::string text;
  std::error_code size_ec;
  const auto size = fs::is_regular_file(path, size_ec) ? fs::file_size(path, size_ec) : 0;
  if (!size_ec && size > 0) {
    text.resize(size);
    in.read(text.data(), static_cast<std::streamsize>(size));
    text.resize(static_cast<size_t>(in.gcount()));  // shorter if it shrank meanwhile
    in.clear(in.rdstate() & ~(std::ios::failbit | std::ios::eofbit));
  }
  text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());  // any rest; pipes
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
