#pragma once
// The fuzzed entry points, shared by the libFuzzer binaries (fuzz_main.cpp)
// and the regression test that replays the corpus and every input a fuzzer
// ever crashed on (tests/test_fuzz_regressions.cpp). Each feeds `data` to one
// loader as a file; a clear error (InputError, or a torch error that main
// prints as one line) is the expected outcome of bad bytes, anything else
// escapes and counts as a finding.
#include <cstddef>
#include <cstdint>
#include <string>

namespace stablebc::fuzz {

int csv_loader(const uint8_t* data, size_t size);        // datasets::load_csv
int rows_json_importer(const uint8_t* data, size_t size); // datasets::load_rows_json
int policy_loader(const uint8_t* data, size_t size);      // models::ExportedPolicy + forward
int checkpoint_loader(const uint8_t* data, size_t size);  // training::load_checkpoint
int hdf5_loader(const uint8_t* data, size_t size);        // sources::load_data on an HDF5 file

// The target of that name ("csv_loader", ...); null for an unknown name.
using Target = int (*)(const uint8_t*, size_t);
Target target_named(const std::string& name);

}  // namespace stablebc::fuzz
