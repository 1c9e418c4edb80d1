#include "tests/fuzz/fuzz_targets.h"

#include <c10/util/Exception.h>
#include <torch/torch.h>
#include <unistd.h>

#include <fstream>

#include "stablebc/common/error.h"
#include "stablebc/datasets/csv_format.h"
#include "stablebc/datasets/rows_json.h"
#include "stablebc/models/policy.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/training/checkpoint.h"

namespace stablebc::fuzz {
namespace {

// One scratch file per process, rewritten for every input.
const std::string& scratch(const char* suffix) {
  static const std::string base = "/tmp/stablebc_fuzz_" + std::to_string(getpid());
  static std::string path;
  path = base + suffix;
  return path;
}

const std::string& as_file(const uint8_t* data, size_t size, const char* suffix) {
  const std::string& path = scratch(suffix);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

template <class Body>
int expect_clear_errors(Body body) {
  try {
    body();
  } catch (const InputError&) {
  } catch (const c10::Error&) {
  }
  return 0;
}

}  // namespace

int hdf5_loader(const uint8_t* data, size_t size) {
  const auto& path = as_file(data, size, ".hdf5");
  // The layout detected, with its default keys, then with robomimic's usual ones.
  for (const char* x : {"", "obs/robot0_joint_pos"}) {
    expect_clear_errors([&] {
      sources::DataSource s;
      s.path = path;
      s.x = x;
      if (*x) s.y = "obs/object";
      sources::load_data(s).data.validate();
    });
  }
  return 0;
}

int csv_loader(const uint8_t* data, size_t size) {
  const auto& path = as_file(data, size, ".csv");
  return expect_clear_errors([&] {
    const auto d = datasets::load_csv(path);
    d.validate();
  });
}

int rows_json_importer(const uint8_t* data, size_t size) {
  const auto& path = as_file(data, size, ".json");
  return expect_clear_errors([&] {
    datasets::RowsJsonLayout layout;
    layout.nx = 2;
    layout.ny = 2;
    layout.nu = 2;
    datasets::load_rows_json(path, layout).validate();
  });
}

int policy_loader(const uint8_t* data, size_t size) {
  const auto& path = as_file(data, size, ".pt");
  return expect_clear_errors([&] {
    models::ExportedPolicy policy(path);
    const auto& info = policy.info();
    if (info.nx >= 0 && info.ny >= 0 && info.nx + info.ny < 4096) {
      torch::NoGradGuard no_grad;
      policy.forward(torch::zeros({2, info.nx + info.ny}));
    }
  });
}

int checkpoint_loader(const uint8_t* data, size_t size) {
  const auto& path = as_file(data, size, ".ckpt");
  return expect_clear_errors([&] {
    models::Policy policy(models::PolicyOptions(2, 2, 2).hidden({8, 8}));
    torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(1e-3));
    training::load_checkpoint(path, "fuzz", policy, adam);
  });
}

Target target_named(const std::string& name) {
  if (name == "csv_loader") return csv_loader;
  if (name == "rows_json_importer") return rows_json_importer;
  if (name == "policy_loader") return policy_loader;
  if (name == "checkpoint_loader") return checkpoint_loader;
  if (name == "hdf5_loader") return hdf5_loader;
  return nullptr;
}

}  // namespace stablebc::fuzz
