// A failed write (a full disk, a size limit) is one clear error and leaves
// neither the target nor a temporary file behind. The disk is "full" through
// RLIMIT_FSIZE: writes past the limit fail with EFBIG, as ENOSPC would, in
// this process only and without root.
#include <gtest/gtest.h>
#include <sys/resource.h>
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

}  // namespace
}  // namespace stablebc
