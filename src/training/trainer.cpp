#include "stablebc/training/trainer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>

#include "stablebc/datasets/batching.h"
#include "stablebc/common/duration.h"
#include "stablebc/training/checkpoint.h"
#include "stablebc/training/fused_adam.h"
#include "stablebc/common/error.h"
#include "stablebc/models/finite_weights.h"

namespace stablebc::training {
namespace {

// Identifies a run: a checkpoint is only resumed by the run that wrote it.
std::string fingerprint(const TrainerOptions& o, const models::Policy& policy,
                        const datasets::Dataset& train, int64_t batch_size) {
  const auto& p = policy->options();
  std::string widths;
  for (auto w : p.hidden()) widths += std::to_string(w) + ",";
  const double checksum = (train.x.sum() + 3.0 * train.y.sum() + 7.0 * train.u.sum()).item<double>();
  // The input normalisation and output map are part of the policy a
  // checkpoint continues: resuming under other ones would train another function.
  auto sum_of = [](const torch::Tensor& t) { return t.defined() ? t.sum().item<double>() : 0.0; };
  const double maps = sum_of(policy->input_mean()) + 3.0 * sum_of(policy->input_std()) +
                      7.0 * sum_of(policy->output_scale()) + 11.0 * sum_of(policy->output_offset());
  const auto& e = o.loss.eigen;
  const std::string criterion = e.stability == loss::Stability::kContinuous
                                    ? ""  // as before the criterion existed: older checkpoints still resume
                                    : fmt::format(" discrete(dt={:.17g},margin={:.17g})", e.dt, e.margin);
  return fmt::format("form={} l_a2={:.17g} l_eig={:.17g} red={}{} lr={:.17g} wd={:.17g} batch={} "
                     "seed={} policy={}-{}[{}]{}-{} maps={:.17g} data={}:{:.17g}",
                     loss::to_string(o.loss.form), o.loss.lambda_a2, o.loss.lambda_eig,
                     loss::to_string(e.reduction), criterion, o.lr, o.weight_decay, batch_size,
                     o.seed, p.nx(), p.ny(), widths, models::to_string(p.activation()), p.nu(),
                     maps, train.size(), checksum);
}

// Data that is finite in float64 but not in the policy's precision (|x| > 3.4e38
// in float32) would make every loss infinite; name the value instead.
void expect_representable(const torch::Tensor& original, const torch::Tensor& converted,
                          const char* what) {
  if (converted.numel() == 0) return;
  const auto lost = torch::isfinite(original) & ~torch::isfinite(converted);
  if (!lost.any().item<bool>()) return;
  const auto bad = lost.nonzero()[0];
  const int64_t row = bad[0].item<int64_t>(), col = bad[1].item<int64_t>();
  throw InputError(fmt::format(
      "training data: {} row {} column {} is {:g}, beyond the policy's {} range (|value| < {:g}); "
      "rescale the data",
      what, row + 1, col + 1, original[row][col].item<double>(),
      converted.scalar_type() == torch::kFloat32 ? "float32" : "floating-point",
      converted.scalar_type() == torch::kFloat32 ? 3.4028234663852886e38 : 1.7976931348623157e308));
}

}  // namespace

std::string history_csv(const std::vector<EpochRecord>& history) {
  std::string text =
      "epoch,total,mse,eig,a2,val_mse,unstable_fraction,skipped_samples,zeroed_gradients,seconds\n";
  for (const auto& r : history)
    text += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{},{},{:.3f}\n", r.epoch,
                        r.total, r.mse, r.eig, r.a2, r.val_mse, r.unstable_fraction,
                        r.skipped_samples, r.zeroed_gradients, r.seconds);
  return text;
}

Trainer::Trainer(models::Policy policy, const dynamics::Dynamics* dyn, TrainerOptions options,
                 std::ostream* log)
    : policy_(std::move(policy)), dyn_(dyn), options_(std::move(options)), log_(log) {
  TORCH_CHECK(options_.epochs >= 0, "Trainer: epochs must be >= 0, got ", options_.epochs);
  TORCH_CHECK(options_.lr > 0, "Trainer: learning rate must be positive, got ", options_.lr);
  TORCH_CHECK(options_.batch_size >= 0, "Trainer: batch size must be >= 0, got ",
              options_.batch_size);
  TORCH_CHECK(options_.loss.form == loss::LossForm::kBC || dyn_ != nullptr,
              "Trainer: the Stable-BC loss needs robot dynamics");
}

int64_t Trainer::resolved_batch_size(int64_t n_train) const {
  if (options_.batch_size > 0) return std::min(options_.batch_size, n_train);
  return std::max<int64_t>(1, n_train / 10);
}

std::vector<EpochRecord> Trainer::fit(const datasets::Dataset& train,
                                      const datasets::Dataset& validation, bool resume) {
  TORCH_CHECK(train.size() > 0, "Trainer: the training set is empty");
  const auto& popt = policy_->options();
  TORCH_CHECK(train.nx() == popt.nx() && train.ny() == popt.ny() && train.nu() == popt.nu(),
              "Trainer: data has nx, ny, nu = ", train.nx(), ", ", train.ny(), ", ", train.nu(),
              " but the policy expects ", popt.nx(), ", ", popt.ny(), ", ", popt.nu());
  const auto dtype = policy_->layers().front()->weight.scalar_type();
  const auto state = train.state().to(dtype).contiguous();
  const auto target = train.u.to(dtype).contiguous();
  expect_representable(train.state(), state, "state");
  expect_representable(train.u, target, "action");
  const int64_t n = train.size();
  const int64_t batch_size = resolved_batch_size(n);
  const bool have_val = validation.size() > 0;
  torch::Tensor val_state, val_target;
  if (have_val) {
    val_state = validation.state().to(dtype);
    val_target = validation.u.to(dtype);
  }

  FusedAdam optimizer(policy_->parameters(),
                      torch::optim::AdamOptions(options_.lr).weight_decay(options_.weight_decay));
  const std::string print = fingerprint(options_, policy_, train, batch_size);
  CheckpointState ckpt;
  const bool checkpoints = !options_.checkpoint_path.empty();
  if (resume && checkpoints && std::filesystem::exists(options_.checkpoint_path)) {
    ckpt = load_checkpoint(options_.checkpoint_path, print, policy_, optimizer);
    if (ckpt.epoch > options_.epochs)
      throw InputError(fmt::format("{}: checkpoint is at epoch {}, beyond the {} epochs asked for; "
                                   "ask for at least {} or start in another folder",
                                   options_.checkpoint_path, ckpt.epoch, options_.epochs, ckpt.epoch));
    if (log_)
      *log_ << fmt::format("[{}] resumed from {} at epoch {}\n", options_.label,
                           options_.checkpoint_path, ckpt.epoch);
  }
  auto& history = ckpt.history;
  const loss::PolicyFn policy_fn = [this](const torch::Tensor& s) { return policy_->forward(s); };
  const double seconds_before = history.empty() ? 0.0 : history.back().seconds;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return seconds_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int64_t first_epoch = ckpt.epoch + 1;
  policy_->train();
  for (int64_t epoch = first_epoch; epoch <= options_.epochs; ++epoch) {
    const auto batches = datasets::make_batches(datasets::epoch_order(n, options_.seed, epoch), batch_size);
    // sums over the epoch's steps: total, mse, eig, a2
    double sums[4] = {0, 0, 0, 0};
    int64_t unstable = 0, skipped = 0;
    std::vector<std::shared_ptr<int64_t>> zeroed;
    zeroed.reserve(batches.size());
    for (size_t b = 0; b < batches.size(); ++b) {
      auto& rows = batches[b];
      auto idx = torch::from_blob(const_cast<int64_t*>(rows.data()),
                                  {static_cast<int64_t>(rows.size())}, torch::kLong);
      auto terms = loss::stable_bc_loss(policy_fn, dyn_, state.index_select(0, idx),
                                        target.index_select(0, idx), popt.nx(), options_.loss);
      auto values = torch::stack({terms.total, terms.mse, terms.eig, terms.a2})
                        .detach().to(torch::kFloat64).contiguous();
      const double* v = values.data_ptr<double>();
      if (!std::isfinite(v[0]))
        throw TrainingDiverged(fmt::format(
            "[{}] loss became non-finite at epoch {}, step {}: total {} (mse {}, eig {}, a2 {}); "
            "try a smaller learning rate or lambda",
            options_.label, epoch, b + 1, v[0], v[1], v[2], v[3]));
      for (int k = 0; k < 4; ++k) sums[k] += v[k];
      unstable += terms.eigen.unstable_samples;
      skipped += terms.eigen.skipped_nonfinite + terms.eigen.skipped_defective;
      policy_->zero_grad(/*set_to_none=*/true);  // backward then moves its gradients in
      terms.total.backward();
      zeroed.push_back(terms.eigen.zeroed_gradients);
      optimizer.step();
    }
    // The loss of each step was finite, but the last update may not be.
    const std::string bad = models::first_non_finite(models::named_weights(*policy_));
    if (!bad.empty())
      throw TrainingDiverged(fmt::format(
          "[{}] weight '{}' became NaN or infinite in epoch {} (its mean loss was {:.5g}); "
          "try a smaller learning rate or lambda",
          options_.label, bad, epoch, sums[0] / static_cast<double>(batches.size())));
    EpochRecord rec;
    rec.epoch = epoch;
    const double steps = static_cast<double>(batches.size());
    rec.total = sums[0] / steps;
    rec.mse = sums[1] / steps;
    rec.eig = sums[2] / steps;
    rec.a2 = sums[3] / steps;
    rec.unstable_fraction = static_cast<double>(unstable) / static_cast<double>(n);
    rec.skipped_samples = skipped;
    for (const auto& z : zeroed) rec.zeroed_gradients += *z;
    const bool log_now = options_.log_every > 0 &&
                         (epoch % options_.log_every == 0 || epoch == options_.epochs || epoch == 1);
    if (have_val && (log_now || epoch == options_.epochs)) {
      torch::NoGradGuard no_grad;
      rec.val_mse = torch::mse_loss(policy_->forward(val_state), val_target).item<double>();
    }
    rec.seconds = elapsed();
    history.push_back(rec);
    if (log_now && log_) {
      const double per_epoch = (rec.seconds - seconds_before) /
                               static_cast<double>(epoch - first_epoch + 1);
      *log_ << fmt::format(
          "[{}] epoch {:>5}/{}  loss {:.5g} (mse {:.5g} eig {:.4g} a2 {:.4g}){}  unstable {:.1f}%"
          "{}  {} eta {}\n",
          options_.label, epoch, options_.epochs, rec.total, rec.mse, rec.eig, rec.a2,
          have_val ? fmt::format("  val {:.5g}", rec.val_mse) : "",
          100.0 * rec.unstable_fraction,
          rec.skipped_samples + rec.zeroed_gradients > 0
              ? fmt::format("  guarded {}+{}", rec.skipped_samples, rec.zeroed_gradients)
              : "",
          format_duration(rec.seconds),
          format_duration(per_epoch * static_cast<double>(options_.epochs - epoch)));
      log_->flush();
    }
    const bool ckpt_now = checkpoints && (epoch == options_.epochs ||
                                          (options_.checkpoint_every > 0 &&
                                           epoch % options_.checkpoint_every == 0));
    if (ckpt_now) {
      ckpt.epoch = epoch;
      save_checkpoint(options_.checkpoint_path, print, policy_, optimizer, ckpt);
    }
  }
  policy_->eval();
  // Finite weights can still overflow in the forward pass (weights of 1e20
  // after a huge learning rate): a policy whose actions on its own training
  // states are not finite is a diverged run, not a result.
  {
    torch::NoGradGuard no_grad;
    const auto finite = torch::isfinite(policy_->forward(state)).all(1);
    const int64_t bad = n - finite.sum().item<int64_t>();
    if (bad > 0)
      throw TrainingDiverged(fmt::format(
          "[{}] after epoch {} the policy's action is NaN or infinite on {} of its {} training "
          "states; try a smaller learning rate or lambda",
          options_.label, options_.epochs, bad, n));
  }
  return history;
}

}  // namespace stablebc::training
