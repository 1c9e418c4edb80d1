// A libFuzzer binary for one target, chosen at compile time
// (-DSTABLEBC_FUZZ_TARGET=csv_loader, ...); see scripts/fuzz.sh.
#include <torch/torch.h>

#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  torch::set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return stablebc::fuzz::STABLEBC_FUZZ_TARGET(data, size);
}
