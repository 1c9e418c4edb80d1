#include "stablebc/onnx/onnx_runtime.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/types.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/onnx/onnx_export.h"

extern char** environ;

namespace stablebc::models {
namespace {

namespace fs = std::filesystem;

// Protocol (policy_server.js MODEL STATE_SIZE): the server runs one row of
// zeros and writes one JSON line
// {"onnxruntime": version, "input": name, "output": name, "state_size": n, "nu": m};
// then for each request [u32 rows, u32 columns, f32 values] it answers
// [u32 rows, u32 nu, f32 values], little-endian. A failure: a message on
// stderr (a file the client reads) and exit.
constexpr int kStartMs = 120000;  // node and ONNX Runtime loading the model
constexpr int kBatchMs = 120000;  // one batch

std::string last_lines(const std::string& path) {
  std::ifstream f(path);
  std::string line, text;
  while (std::getline(f, line))
    if (!line.empty()) text = line;  // the last non-empty line holds the reason
  return text;
}

std::string unique_temporary(const std::string& stem) {
  static int counter = 0;
  return (fs::temp_directory_path() / fmt::format("stablebc-{}-{}-{}", stem, ::getpid(), ++counter)).string();
}

}  // namespace

std::string onnx_runtime_dir() {
  if (const char* dir = std::getenv("STABLEBC_ONNX_DIR"); dir && *dir) return dir;
  return STABLEBC_SOURCE_DIR "/scripts/onnx";
}

OnnxRuntimeSession::OnnxRuntimeSession(const std::string& onnx_path, int64_t state_size, int64_t nu)
    : model_(onnx_path), state_size_(state_size), nu_(nu) {
  const std::string dir = onnx_runtime_dir();
  const std::string server = dir + "/policy_server.js";
  if (!fs::exists(server)) throw InputError(server + " not found (set STABLEBC_ONNX_DIR to the folder with it)");
  if (!fs::exists(dir + "/node_modules/onnxruntime-node/package.json"))
    throw InputError(fmt::format("ONNX Runtime is not installed in {}: sh scripts/setup.sh installs it "
                                 "(npm ci --ignore-scripts there)",
                                 dir));
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw InputError(std::string("socketpair: ") + std::strerror(errno));
  // node's stderr: a file of our own (mkstemp: created exclusively), read for its reason on a failure.
  std::string log_template = (fs::temp_directory_path() / "stablebc-onnxruntime-XXXXXX").string();
  const int log_fd = ::mkstemp(log_template.data());
  if (log_fd < 0) {
    ::close(sv[0]);
    ::close(sv[1]);
    throw InputError(std::string("cannot create a temporary file for ONNX Runtime's messages: ") + std::strerror(errno));
  }
  log_ = log_template;
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_adddup2(&files, sv[1], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&files, sv[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&files, log_fd, STDERR_FILENO);
  std::string node = "node";
  std::string columns = std::to_string(state_size_);
  std::vector<char*> argv = {node.data(), const_cast<char*>(server.c_str()), const_cast<char*>(model_.c_str()),
                             columns.data(), nullptr};
  pid_t pid = -1;
  const int err = ::posix_spawnp(&pid, "node", &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  ::close(sv[1]);
  ::close(log_fd);
  if (err != 0) {
    ::close(sv[0]);
    std::remove(log_.c_str());
    throw InputError(fmt::format("cannot start node for ONNX Runtime ({}): sh scripts/setup.sh installs "
                                 "Node.js and onnxruntime-node",
                                 std::strerror(err)));
  }
  fd_ = sv[0];
  pid_ = pid;
  try {
    read_hello();
  } catch (...) {
    shutdown();  // the destructor does not run for a constructor that throws
    throw;
  }
}

void OnnxRuntimeSession::read_hello() {
  std::string line;
  char c = 0;
  while (true) {
    receive_all(&c, 1, kStartMs);
    if (c == '\n') break;
    line += c;
    if (line.size() > 4096) fail("a garbled first line");
  }
  try {
    const auto j = nlohmann::json::parse(line);
    version_ = j.at("onnxruntime").get<std::string>();
    if (j.at("state_size").get<int64_t>() != state_size_ || j.at("nu").get<int64_t>() != nu_)
      fail(fmt::format("the model takes {} and gives {} values; expected {} and {}",
                       j.at("state_size").dump(), j.at("nu").dump(), state_size_, nu_));
  } catch (const nlohmann::json::exception&) {
    fail("a garbled first line: " + line);
  }
}

OnnxRuntimeSession::~OnnxRuntimeSession() { shutdown(); }

void OnnxRuntimeSession::shutdown() noexcept {
  if (fd_ >= 0) ::close(fd_);  // the server sees the end of its input and exits
  fd_ = -1;
  if (pid_ > 0) {
    int status = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  pid_ = -1;
  if (!log_.empty()) std::remove(log_.c_str());
  log_.clear();
}

void OnnxRuntimeSession::fail(const std::string& what) {
  // Close our end (a healthy server then exits too) and give node a moment to
  // finish writing its reason; the session is unusable from here on.
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (pid_ > 0) {
    int status = 0;
    for (int i = 0; i < 200; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) != 0) {
        pid_ = -1;  // reaped (or gone): nothing left to wait for
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  const std::string reason = last_lines(log_);
  shutdown();
  throw InputError(fmt::format("{}: ONNX Runtime: {}{}", model_, what, reason.empty() ? "" : ": " + reason));
}

void OnnxRuntimeSession::send_all(const void* p, size_t n) {
  const char* b = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t k = ::send(fd_, b, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) fail("the server stopped");
    b += k;
    n -= static_cast<size_t>(k);
  }
}

void OnnxRuntimeSession::receive_all(void* p, size_t n, int timeout_ms) {
  char* b = static_cast<char*>(p);
  while (n > 0) {
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) fail(fmt::format("no answer within {} s", timeout_ms / 1000));
    const ssize_t k = ::recv(fd_, b, n, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) fail("the server stopped");
    b += k;
    n -= static_cast<size_t>(k);
  }
}

std::vector<float> OnnxRuntimeSession::run(const float* states, int64_t rows) {
  if (fd_ < 0) throw InputError(model_ + ": ONNX Runtime: the session ended after an earlier error");
  const uint32_t header[2] = {static_cast<uint32_t>(rows), static_cast<uint32_t>(state_size_)};
  send_all(header, sizeof header);
  send_all(states, static_cast<size_t>(rows * state_size_) * sizeof(float));
  uint32_t answer[2] = {0, 0};
  receive_all(answer, sizeof answer, kBatchMs);
  if (answer[0] != header[0] || answer[1] != static_cast<uint32_t>(nu_))
    fail(fmt::format("answered {} x {} for {} rows", answer[0], answer[1], rows));
  std::vector<float> actions(static_cast<size_t>(rows * nu_));
  receive_all(actions.data(), actions.size() * sizeof(float), kBatchMs);
  return actions;
}

namespace {

class OnnxBackend final : public PolicyBackend {
 public:
  explicit OnnxBackend(const ExportedPolicy& policy)
      : file_(unique_temporary("policy") + ".onnx"), registered_(file_), nu_(policy.info().nu) {
    export_onnx(policy, file_);
    try {
      session_ = std::make_unique<OnnxRuntimeSession>(file_, policy.info().nx + policy.info().ny, policy.info().nu);
    } catch (...) {
      std::remove(file_.c_str());
      throw;
    }
  }
  ~OnnxBackend() override {
    session_.reset();
    std::remove(file_.c_str());
  }
  std::string name() const override { return "onnx"; }
  torch::Tensor forward(const torch::Tensor& state) override {
    auto a = session_->run(state.data_ptr<float>(), state.size(0));
    return torch::from_blob(a.data(), {state.size(0), nu_}, torch::kFloat32).clone();
  }

 private:
  std::string file_;
  TemporaryFile registered_;  // removed on SIGINT/SIGTERM too
  int64_t nu_;
  std::unique_ptr<OnnxRuntimeSession> session_;
};

}  // namespace

std::unique_ptr<PolicyBackend> onnx_backend(const ExportedPolicy& policy) {
  return std::make_unique<OnnxBackend>(policy);
}

}  // namespace stablebc::models
