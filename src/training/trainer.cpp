#include "stablebc/training/trainer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <array>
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
  // Clipping joined later: unclipped runs keep the fingerprint of their older checkpoints.
  const std::string clip = o.grad_clip > 0 ? fmt::format(" clip={:.17g}", o.grad_clip) : "";
  return fmt::format("form={} l_a2={:.17g} l_eig={:.17g} red={}{} lr={:.17g} wd={:.17g}{} batch={} "
                     "seed={} policy={}-{}[{}]{}-{} maps={:.17g} data={}:{:.17g}",
                     loss::to_string(o.loss.form), o.loss.lambda_a2, o.loss.lambda_eig,
                     loss::to_string(e.reduction), criterion, o.lr, o.weight_decay, clip, batch_size,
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

namespace {

// What one epoch's steps add up (the means of an EpochRecord, before dividing).
struct EpochSums {
  double total = 0, mse = 0, eig = 0, a2 = 0;
  int64_t steps = 0, unstable = 0, skipped = 0, eigvals = 0;
  // Each step's count of zeroed eigenvalue gradients, filled in by its backward pass.
  std::vector<std::shared_ptr<int64_t>> zeroed;
};

// The step's loss terms as doubles; TrainingDiverged on a non-finite total.
std::array<double, 4> finite_terms(const loss::LossTerms& terms, const std::string& label, int64_t epoch,
                                   size_t step) {
  auto values = torch::stack({terms.total, terms.mse, terms.eig, terms.a2}).detach().to(torch::kFloat64).contiguous();
  const double* v = values.data_ptr<double>();
  if (!std::isfinite(v[0]))
    throw TrainingDiverged(fmt::format(
        "[{}] loss became non-finite at epoch {}, step {}: total {} (mse {}, eig {}, a2 {}); "
        "try a smaller learning rate or lambda",
        label, epoch, step + 1, v[0], v[1], v[2], v[3]));
  return {v[0], v[1], v[2], v[3]};
}

// The loss of each step was finite, but the last update may not be.
void expect_finite_weights(models::Policy policy, const std::string& label, int64_t epoch,
                           double mean_loss) {
  const std::string bad = models::first_non_finite(models::named_weights(*policy));
  if (!bad.empty())
    throw TrainingDiverged(fmt::format(
        "[{}] weight '{}' became NaN or infinite in epoch {} (its mean loss was {:.5g}); "
        "try a smaller learning rate or lambda",
        label, bad, epoch, mean_loss));
}

// Finite weights can still overflow in the forward pass (weights of 1e20
// after a huge learning rate): a policy whose actions on its own training
// states are not finite is a diverged run, not a result.
void expect_finite_actions(models::Policy policy, const torch::Tensor& state, const std::string& label,
                           int64_t epochs) {
  torch::NoGradGuard no_grad;
  const int64_t n = state.size(0);
  const auto finite = torch::isfinite(policy->forward(state)).all(1);
  const int64_t bad = n - finite.sum().item<int64_t>();
  if (bad > 0)
    throw TrainingDiverged(fmt::format(
        "[{}] after epoch {} the policy's action is NaN or infinite on {} of its {} training "
        "states; try a smaller learning rate or lambda",
        label, epochs, bad, n));
}

EpochRecord epoch_record(const EpochSums& s, int64_t epoch, int64_t rows) {
  EpochRecord rec;
  rec.epoch = epoch;
  const double steps = static_cast<double>(s.steps);
  rec.total = s.total / steps;
  rec.mse = s.mse / steps;
  rec.eig = s.eig / steps;
  rec.a2 = s.a2 / steps;
  rec.unstable_fraction = static_cast<double>(s.unstable) / static_cast<double>(rows);
  rec.skipped_samples = s.skipped;
  rec.eigvals_samples = s.eigvals;
  for (const auto& z : s.zeroed) rec.zeroed_gradients += *z;
  return rec;
}

// "[label] epoch   100/4000  loss ... unstable 3.1% (eigvals 12)  0m12s eta 7m40s"
// (eigvals: the epoch's samples whose A reached torch::linalg::eigvals; the rest
// were decided by the certificates of loss/eigen_term.h)
std::string progress_line(const EpochRecord& rec, const TrainerOptions& o, bool have_val, double per_epoch) {
  return fmt::format(
      "[{}] epoch {:>5}/{}  loss {:.5g} (mse {:.5g} eig {:.4g} a2 {:.4g}){}  unstable {:.1f}%{}"
      "{}  {} eta {}\n",
      o.label, rec.epoch, o.epochs, rec.total, rec.mse, rec.eig, rec.a2,
      have_val ? fmt::format("  val {:.5g}", rec.val_mse) : "", 100.0 * rec.unstable_fraction,
      o.loss.form == loss::LossForm::kBC ? "" : fmt::format(" (eigvals {})", rec.eigvals_samples),
      rec.skipped_samples + rec.zeroed_gradients > 0
          ? fmt::format("  guarded {}+{}", rec.skipped_samples, rec.zeroed_gradients)
          : "",
      format_duration(rec.seconds), format_duration(per_epoch * static_cast<double>(o.epochs - rec.epoch)));
}

// One pass over the batches: a step each, clipped when asked, every loss finite.
EpochSums run_epoch(models::Policy policy, const dynamics::Dynamics* dyn, const TrainerOptions& o,
                    const std::vector<std::vector<int64_t>>& batches, const torch::Tensor& state,
                    const torch::Tensor& target, int64_t epoch, torch::optim::Optimizer& optimizer) {
  const loss::PolicyFn policy_fn = [policy](const torch::Tensor& s) mutable { return policy->forward(s); };
  EpochSums sums;
  sums.zeroed.reserve(batches.size());
  for (size_t b = 0; b < batches.size(); ++b) {
    const auto& rows = batches[b];
    auto idx = torch::from_blob(const_cast<int64_t*>(rows.data()), {static_cast<int64_t>(rows.size())}, torch::kLong);
    auto terms = loss::stable_bc_loss(policy_fn, dyn, state.index_select(0, idx), target.index_select(0, idx),
                                      policy->options().nx(), o.loss);
    const auto v = finite_terms(terms, o.label, epoch, b);
    sums.total += v[0], sums.mse += v[1], sums.eig += v[2], sums.a2 += v[3];
    sums.unstable += terms.eigen.unstable_samples;
    sums.skipped += terms.eigen.skipped_nonfinite + terms.eigen.skipped_defective;
    sums.eigvals += terms.eigen.eigvals_samples;
    policy->zero_grad(/*set_to_none=*/true);  // backward then moves its gradients in
    terms.total.backward();
    sums.zeroed.push_back(terms.eigen.zeroed_gradients);
    if (o.grad_clip > 0) torch::nn::utils::clip_grad_norm_(policy->parameters(), o.grad_clip);
    optimizer.step();
  }
  sums.steps = static_cast<int64_t>(batches.size());
  return sums;
}

// The checkpoint to continue from with `resume`, else a fresh start.
CheckpointState resume_from(bool resume, const TrainerOptions& o, const std::string& print, models::Policy policy,
                            FusedAdam& optimizer, std::ostream* log) {
  CheckpointState ckpt;
  if (!resume || !std::filesystem::exists(o.checkpoint_path)) return ckpt;
  ckpt = load_checkpoint(o.checkpoint_path, print, policy, optimizer);
  if (ckpt.epoch > o.epochs)
    throw InputError(fmt::format("{}: checkpoint is at epoch {}, beyond the {} epochs asked for; "
                                 "ask for at least {} or start in another folder",
                                 o.checkpoint_path, ckpt.epoch, o.epochs, ckpt.epoch));
  if (log) *log << fmt::format("[{}] resumed from {} at epoch {}\n", o.label, o.checkpoint_path, ckpt.epoch);
  return ckpt;
}

}  // namespace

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
  const bool checkpoints = !options_.checkpoint_path.empty();
  CheckpointState ckpt = resume_from(resume && checkpoints, options_, print, policy_, optimizer, log_);
  auto& history = ckpt.history;
  const double seconds_before = history.empty() ? 0.0 : history.back().seconds;
  const auto start = std::chrono::steady_clock::now();
  const int64_t first_epoch = ckpt.epoch + 1;
  policy_->train();
  for (int64_t epoch = first_epoch; epoch <= options_.epochs; ++epoch) {
    const auto batches = datasets::make_batches(datasets::epoch_order(n, options_.seed, epoch), batch_size);
    const EpochSums sums = run_epoch(policy_, dyn_, options_, batches, state, target, epoch, optimizer);
    expect_finite_weights(policy_, options_.label, epoch, sums.total / static_cast<double>(sums.steps));
    EpochRecord rec = epoch_record(sums, epoch, n);
    const bool log_now = options_.log_every > 0 &&
                         (epoch % options_.log_every == 0 || epoch == options_.epochs || epoch == 1);
    if (have_val && (log_now || epoch == options_.epochs)) {
      torch::NoGradGuard no_grad;
      rec.val_mse = torch::mse_loss(policy_->forward(val_state), val_target).item<double>();
    }
    rec.seconds = seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    history.push_back(rec);
    if (log_now && log_) {
      const double per_epoch = (rec.seconds - seconds_before) / static_cast<double>(epoch - first_epoch + 1);
      *log_ << progress_line(rec, options_, have_val, per_epoch);
      log_->flush();
    }
    const bool ckpt_now = checkpoints && (epoch == options_.epochs ||
                                          (options_.checkpoint_every > 0 && epoch % options_.checkpoint_every == 0));
    if (ckpt_now) {
      ckpt.epoch = epoch;
      save_checkpoint(options_.checkpoint_path, print, policy_, optimizer, ckpt);
    }
  }
  policy_->eval();
  expect_finite_actions(policy_, state, options_.label, options_.epochs);
  return history;
}

}  // namespace stablebc::training
