// A failed write (a full disk, a size limit) is one clear error and leaves
// neither the target nor a temporary file behind. The disk is "full" through
// RLIMIT_FSIZE: writes past the limit fail with EFBIG, as ENOSPC would, in
// this process only and without root.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <torch/torch.h>

#include <csignal>
#include <filesystem>
#include <string>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/training/checkpoint.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;
namespace fs = std::filesystem;

// Files larger than `bytes` cannot be written while this lives.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    previous_signal_ = std::signal(SIGXFSZ, SIG_IGN);  // fail the write instead of killing us
    getrlimit(RLIMIT_FSIZE, &previous_);
    rlimit limited = previous_;
    limited.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limited);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &previous_);
    std::signal(SIGXFSZ, previous_signal_);
  }

 private:
  rlimit previous_{};
  void (*previous_signal_)(int) = nullptr;
};

size_t files_in(const std::string& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, AFullDiskIsOneErrorAndLeavesNoTemporary) {
  TempDir dir;
  const FileSizeLimit limit(1000);
  EXPECT_THROW_WITH(write_text_atomically(dir.file("big.txt"), std::string(5000, 'x')), InputError,
                    "big.txt", "write failed", "File too large");
  EXPECT_EQ(files_in(dir.path()), 0u);
}

TEST(AtomicFile, CheckpointAndPolicyOnAFullDiskAreErrorsNotAborts) {
  TempDir dir;
  models::Policy p(models::PolicyOptions(2, 2, 2).hidden({64, 64}));
  p->reset_parameters(models::make_generator(1));
  torch::optim::Adam adam(p->parameters(), torch::optim::AdamOptions(1e-3));
  const FileSizeLimit limit(4096);
  EXPECT_THROW_WITH(training::save_checkpoint(dir.file("checkpoint.pt"), "f", p, adam, {1, {}}),
                    InputError, "checkpoint.pt", "File too large");
  EXPECT_THROW_WITH(models::export_policy(p, {"bc", "single_integrator", "t"}, dir.file("policy.pt")),
                    InputError, "policy.pt", "File too large");
  EXPECT_EQ(files_in(dir.path()), 0u);
}

TEST(AtomicFile, ADirectoryAsTargetIsNamed) {
  TempDir dir;
  fs::create_directories(dir.file("out"));
  EXPECT_THROW_WITH(write_text_atomically(dir.file("out"), "x"), InputError, "out",
                    "is a directory");
}

TEST(AtomicFile, SweepRemovesTheLeftoversOfInterruptedWritesOnly) {
  stablebc::testing::TempDir dir;
  namespace fs = std::filesystem;
  fs::create_directories(dir.file("runs/bc"));
  const std::vector<std::string> leftovers = {"a.png.tmp123", "a.png.tmp123.gp", "a.png.tmp123.log",
                                              "a.png.tmp123.gp.tmp9", "runs/bc/checkpoint.pt.tmp5"};
  const std::vector<std::string> kept = {"notes.tmp", "a.tmpx", "tmp123", "a.png", "runs/bc/x.json"};
  for (const auto& f : leftovers) stablebc::testing::write_file(dir.file(f), "x");
  for (const auto& f : kept) stablebc::testing::write_file(dir.file(f), "x");
  EXPECT_EQ(sweep_temporaries(dir.path()), 5u);  // below the folder too
  for (const auto& f : leftovers) EXPECT_FALSE(fs::exists(dir.file(f))) << f;
  for (const auto& f : kept) EXPECT_TRUE(fs::exists(dir.file(f))) << f;
  EXPECT_EQ(sweep_temporaries(dir.file("missing")), 0u);
}

TEST(AtomicFile, ATerminatedProcessRemovesItsRegisteredTemporaries) {
  stablebc::testing::TempDir dir;
  const std::string tmp = dir.file("figure.png.tmp42"), done = dir.file("figure.png.tmp43");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the child: only calls that are safe after fork in a threaded process
    remove_temporaries_on_signal();
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT, 0644), fd2 = ::open(done.c_str(), O_WRONLY | O_CREAT, 0644);
    ::close(fd), ::close(fd2);
    { const TemporaryFile finished(done); }  // no longer registered: a file of its owner's now
    const TemporaryFile registered(tmp);
    ::raise(SIGTERM);
    ::_exit(0);  // not reached: the handler ends the process by the signal
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  EXPECT_FALSE(std::filesystem::exists(tmp));
  EXPECT_TRUE(std::filesystem::exists(done));

  // A process started ignoring SIGINT (a background job of a script) keeps ignoring it.
  const pid_t ignoring = ::fork();
  ASSERT_GE(ignoring, 0);
  if (ignoring == 0) {
    ::signal(SIGINT, SIG_IGN);
    remove_temporaries_on_signal();
    ::raise(SIGINT);
    ::_exit(7);  // reached: the signal was ignored
  }
  ASSERT_EQ(::waitpid(ignoring, &status, 0), ignoring);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 7) << "status " << status;
}

}  // namespace
}  // namespace stablebc
