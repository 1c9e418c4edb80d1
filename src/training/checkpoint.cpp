#include "stablebc/training/checkpoint.h"

#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/zip_archive.h"
#include "stablebc/models/finite_weights.h"

namespace stablebc::training {
namespace {

constexpr int64_t kHistoryColumns = 10;

torch::Tensor history_to_tensor(const std::vector<EpochRecord>& history) {
  auto t = torch::zeros({static_cast<int64_t>(history.size()), kHistoryColumns}, torch::kFloat64);
  auto a = t.accessor<double, 2>();
  for (size_t i = 0; i < history.size(); ++i) {
    const auto& r = history[i];
    const double row[kHistoryColumns] = {static_cast<double>(r.epoch), r.total, r.mse, r.eig, r.a2,
                                         r.val_mse, r.unstable_fraction,
                                         static_cast<double>(r.skipped_samples),
                                         static_cast<double>(r.zeroed_gradients), r.seconds};
    for (int64_t c = 0; c < kHistoryColumns; ++c) a[static_cast<int64_t>(i)][c] = row[c];
  }
  return t;
}

std::vector<EpochRecord> history_from_tensor(const torch::Tensor& t) {
  std::vector<EpochRecord> history;
  auto a = t.accessor<double, 2>();
  for (int64_t i = 0; i < t.size(0); ++i) {
    EpochRecord r;
    r.epoch = static_cast<int64_t>(a[i][0]);
    r.total = a[i][1];
    r.mse = a[i][2];
    r.eig = a[i][3];
    r.a2 = a[i][4];
    r.val_mse = a[i][5];
    r.unstable_fraction = a[i][6];
    r.skipped_samples = static_cast<int64_t>(a[i][7]);
    r.zeroed_gradients = static_cast<int64_t>(a[i][8]);
    r.seconds = a[i][9];
    history.push_back(r);
  }
  return history;
}

}  // namespace

void save_checkpoint(const std::string& path, const std::string& fingerprint,
                     models::Policy& policy, torch::optim::Optimizer& optimizer,
                     const CheckpointState& state) {
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive policy_archive, optimizer_archive;
  policy->save(policy_archive);
  optimizer.save(optimizer_archive);
  archive.write("policy", policy_archive);
  archive.write("optimizer", optimizer_archive);
  archive.write("fingerprint", c10::IValue(fingerprint));
  archive.write("epoch", torch::tensor(state.epoch, torch::kLong));
  archive.write("history", history_to_tensor(state.history));
  // Serialised in memory first: LibTorch's file writer finishes the archive in
  // its destructor, where a full disk would end the program.
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_bytes_atomically(path, bytes.str());
}

CheckpointState load_checkpoint(const std::string& path, const std::string& fingerprint,
                                models::Policy& policy, torch::optim::Optimizer& optimizer) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": checkpoint not found");
  const std::string bytes = read_verified_archive(path);
  torch::serialize::InputArchive archive;
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a readable checkpoint");
  }
  c10::IValue stored;
  if (!archive.try_read("fingerprint", stored) || !stored.isString())
    throw InputError(path + ": not a stablebc checkpoint (no fingerprint)");
  if (stored.toStringRef() != fingerprint)
    throw InputError(path + ": checkpoint was written by a run with another configuration "
                            "or data; delete it or choose another --out");
  torch::serialize::InputArchive policy_archive, optimizer_archive;
  archive.read("policy", policy_archive);
  archive.read("optimizer", optimizer_archive);
  torch::Tensor epoch, history;
  try {
    policy->load(policy_archive);
    policy->refresh_flags();
    optimizer.load(optimizer_archive);
    archive.read("epoch", epoch);
    archive.read("history", history);
  } catch (const c10::Error&) {
    throw InputError(path + ": checkpoint does not match this policy or optimiser");
  }
  models::expect_finite_weights(models::named_weights(*policy), path,
                                "(the run it comes from diverged; delete it to start afresh)");
  return {epoch.item<int64_t>(), history_from_tensor(history.contiguous())};
}

}  // namespace stablebc::training
