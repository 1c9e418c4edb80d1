// Replays the fuzzers' seed corpus and every input a fuzzer once crashed on
// (tests/fuzz/corpus/<target>/, tests/fuzz/regressions/<target>/) through the
// same entry points, in the normal test suite: each must end in a clear
// error or a result, never a crash or another exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_targets.h"

namespace stablebc::fuzz {
namespace {

namespace fs = std::filesystem;

class FuzzInputs : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzInputs, EndInAResultOrAClearError) {
  const auto target = target_named(GetParam());
  ASSERT_NE(target, nullptr);
  size_t replayed = 0;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(STABLEBC_FUZZ_DIR) / kind / GetParam();
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      SCOPED_TRACE(entry.path().string());
      EXPECT_NO_THROW(target(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0u) << "no corpus for " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Loaders, FuzzInputs,
                         ::testing::Values("csv_loader", "rows_json_importer", "policy_loader",
                                           "checkpoint_loader", "hdf5_loader"));

}  // namespace
}  // namespace stablebc::fuzz
