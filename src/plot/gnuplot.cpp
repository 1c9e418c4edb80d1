#include "stablebc/plot/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::plot {

std::string datablock(const std::string& name, const std::string& rows) {
  return "$" + name + " << EOD\n" + rows + (rows.empty() || rows.back() == '\n' ? "" : "\n") + "EOD\n";
}

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

namespace {

// gnuplot on the PATH, looked for without a shell (a shell may fail to start
// for reasons of its own, such as no free file descriptors).
bool gnuplot_on_path() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && ::access((dir + "/gnuplot").c_str(), X_OK) == 0) return true;
  return false;
}

// What a wait status says, in words.
std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "wait status " + std::to_string(status);
}

// Empty if `path` holds a whole PNG (its signature first, its IEND chunk
// last), else what is wrong. gnuplot exits 0 even when its writes failed.
std::string png_problem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "it wrote no PNG";
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const std::string signature("\x89PNG\r\n\x1a\n", 8), end("IEND\xae\x42\x60\x82", 8);
  if (bytes.size() >= 20 && bytes.compare(0, 8, signature) == 0 && bytes.compare(bytes.size() - 8, 8, end) == 0)
    return "";
  std::string why = "it wrote a truncated PNG (" + std::to_string(bytes.size()) + " bytes, no IEND chunk)";
  struct statvfs fs;
  if (::statvfs(path.c_str(), &fs) == 0 && static_cast<double>(fs.f_bavail) * fs.f_frsize < 1e6)
    why += "; its file system has " + std::to_string(fs.f_bavail * fs.f_frsize) + " bytes free (No space left on device)";
  return why;
}

// Runs gnuplot on `script` with its output in `log`, without a shell (whose
// own failures, such as no free file descriptor, would hide the reason), and
// returns its wait status. InputError naming `png` if it cannot be started.
int run_gnuplot(const std::string& png, const std::string& script, const std::string& log) {
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw InputError(png + ": cannot run gnuplot: " + log + ": " + std::strerror(errno));
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_adddup2(&files, log_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&files, log_fd, STDERR_FILENO);
  std::string name = "gnuplot", path = script;
  char* argv[] = {name.data(), path.data(), nullptr};
  pid_t pid = 0;
  const int err = ::posix_spawnp(&pid, "gnuplot", &files, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&files);
  ::close(log_fd);
  if (err != 0) throw InputError(png + ": cannot run gnuplot (" + std::strerror(err) + ")");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw InputError(png + ": cannot wait for gnuplot (" + std::strerror(errno) + ")");
  }
  return status;
}

}  // namespace

void render_png(const std::string& png_path, const std::string& commands, int width, int height) {
  if (!gnuplot_on_path())
    throw InputError(png_path + ": cannot draw the figure: gnuplot is not installed "
                                "(scripts/setup.sh installs gnuplot-nox)");
  write_atomically(png_path, [&](const std::string& tmp_png) {
    const std::string script_path = tmp_png + ".gp";
    const std::string log_path = tmp_png + ".log";
    const TemporaryFile script_file(script_path), log_file(log_path);
    struct RemoveOnExit {  // on every way out, a throw included
      const std::string& a;
      const std::string& b;
      ~RemoveOnExit() {
        std::error_code ec;
        std::filesystem::remove(a, ec);
        std::filesystem::remove(b, ec);
      }
    } remove_on_exit{script_path, log_path};
    std::ostringstream script;
    script << "set terminal pngcairo size " << width << "," << height << " noenhanced font 'DejaVu Sans,10'\n"
           << "set output " << quoted(tmp_png) << "\n"
           << commands << "\nunset output\n";
    // Written as every file is, so that a full disk or a read-only folder says so here.
    write_text_atomically(script_path, script.str());
    const int status = run_gnuplot(png_path, script_path, log_path);
    std::string first_error;
    {
      std::ifstream log(log_path);
      std::string line;
      while (std::getline(log, line))
        if (!line.empty() && first_error.empty() && line.find_first_not_of(" ^") != std::string::npos)
          first_error = line;
    }
    if (status != 0)
      throw InputError(png_path + ": gnuplot failed: " + (first_error.empty() ? "" : first_error + "; ") +
                       describe_status(status));
    if (const auto problem = png_problem(tmp_png); !problem.empty())
      throw InputError(png_path + ": gnuplot failed: " + problem + "; the old figure is kept");
  });
}

const char* series_colour(size_t index) {
  static const char* const kPalette[] = {"#7f7f7f", "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#d62728"};
  return kPalette[index % 7];
}

}  // namespace stablebc::plot
