#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/dynamics/single_integrator.h"
#include "stablebc/training/demo_data.h"
#include "stablebc/training/train_run.h"
#include "stablebc/training/trainer.h"
#include "stablebc/tasks/intersection_task.h"
#include "tests/support/test_support.h"

namespace stablebc::training {
namespace {

using stablebc::testing::TempDir;

datasets::Dataset small_data() {
  DemoDataOptions o;
  o.episodes = 4;
  o.steps = 10;
  return make_demo_data(o);
}

TrainRunConfig stable_config(const std::string& out, int64_t epochs) {
  TrainRunConfig c;
  c.loss = training::Loss::kStableBC;
  c.hidden = {16, 16};
  c.seed = 3;
  c.trainer.epochs = epochs;
  c.trainer.lr = 1e-3;
  c.trainer.log_every = 0;
  c.out_dir = out;
  return c;
}

std::vector<torch::Tensor> weights(const models::Policy& p) {
  std::vector<torch::Tensor> w;
  for (const auto& t : p->parameters()) w.push_back(t.detach().clone());
  return w;
}

bool identical(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!torch::equal(a[i], b[i])) return false;
  return true;
}

TEST(Trainer, LossDecreasesOnDemoData) {
  TempDir dir;
  const auto r = run_training(stable_config(dir.path(), 40), small_data(), nullptr);
  ASSERT_EQ(r.history.size(), 40u);
  EXPECT_LT(r.history.back().mse, 0.5 * r.history.front().mse);
  for (const char* f : {"policy.pt", "checkpoint.pt", "config.json", "loss_curve.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir.file(f))) << f;
}

TEST(Trainer, SameSeedSameWeightsBitForBit) {
  TempDir a, b, c;
  const auto data = small_data();
  const auto ra = run_training(stable_config(a.path(), 8), data, nullptr);
  const auto rb = run_training(stable_config(b.path(), 8), data, nullptr);
  EXPECT_TRUE(identical(weights(ra.policy), weights(rb.policy)));
  auto other = stable_config(c.path(), 8);
  other.seed = 4;
  EXPECT_FALSE(identical(weights(ra.policy), weights(run_training(other, data, nullptr).policy)));
}

TEST(Trainer, ResumeGivesTheSameWeightsAsAnUninterruptedRun) {
  TempDir full, part;
  const auto data = small_data();
  const auto uninterrupted = run_training(stable_config(full.path(), 10), data, nullptr);
  // "Interrupted" after 4 epochs: the checkpoint of a 4-epoch run, then resumed to 10.
  run_training(stable_config(part.path(), 4), data, nullptr);
  auto resumed_cfg = stable_config(part.path(), 10);
  resumed_cfg.resume = true;
  const auto resumed = run_training(resumed_cfg, data, nullptr);
  EXPECT_TRUE(identical(weights(uninterrupted.policy), weights(resumed.policy)));
  ASSERT_EQ(resumed.history.size(), 10u);
  EXPECT_EQ(resumed.history[9].total, uninterrupted.history[9].total);
}

TEST(Trainer, CheckpointOfAnotherConfigurationIsRefused) {
  TempDir dir;
  const auto data = small_data();
  run_training(stable_config(dir.path(), 2), data, nullptr);
  auto other = stable_config(dir.path(), 4);
  other.trainer.lr = 5e-4;
  other.resume = true;
  EXPECT_THROW_WITH(run_training(other, data, nullptr), InputError, "another configuration");
}

TEST(Trainer, NonFiniteLossIsAClearError) {
  TempDir dir;
  auto data = small_data();
  data.u[3][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_WITH(run_training(stable_config(dir.path(), 2), data, nullptr), TrainingDiverged,
                    "non-finite", "epoch 1");
}

TEST(Trainer, DefaultBatchIsTenthOfTheData) {
  models::Policy p(models::PolicyOptions(2, 2, 2));
  dynamics::SingleIntegrator dyn(2);
  Trainer t(p, &dyn, {}, nullptr);
  EXPECT_EQ(t.resolved_batch_size(200), 20);
  EXPECT_EQ(t.resolved_batch_size(5), 1);
}

TEST(Trainer, GradClipBoundsTheStepAndIsInertAboveTheNorm) {
  TempDir dir;
  const auto data = small_data();
  auto plain = stable_config(dir.file("plain"), 3);
  models::Policy initial(models::PolicyOptions(data.nx(), data.ny(), data.nu()).hidden(plain.hidden));
  initial->reset_parameters(models::make_generator(derive_seed(plain.seed, SeedPurpose::kWeights)));
  const auto w0 = weights(initial);  // what run_training starts from
  const auto base = run_training(plain, data, nullptr);
  auto loose = plain;  // far above any gradient norm here: clipping never acts
  loose.trainer.grad_clip = 1e9;
  loose.out_dir = dir.file("loose");
  EXPECT_TRUE(identical(weights(base.policy), weights(run_training(loose, data, nullptr).policy)));
  auto tight = plain;  // gradients of norm 1e-12 meet Adam's eps (1e-8): steps ~1e-4 of the unclipped
  tight.trainer.grad_clip = 1e-12;
  tight.out_dir = dir.file("tight");
  const auto clipped = weights(run_training(tight, data, nullptr).policy);
  double moved_base = 0, moved_clipped = 0;
  const auto wb = weights(base.policy);
  for (size_t i = 0; i < w0.size(); ++i) {
    moved_base += (wb[i] - w0[i]).abs().sum().item<double>();
    moved_clipped += (clipped[i] - w0[i]).abs().sum().item<double>();
  }
  EXPECT_GT(moved_base, 0);
  EXPECT_LT(moved_clipped, 1e-2 * moved_base) << moved_clipped << " vs " << moved_base;
}

TEST(Trainer, UnknownLossIsAnInputError) {
  EXPECT_THROW_WITH(parse_loss("gail"), InputError, "unknown loss 'gail'", "bc or stable_bc");
  EXPECT_EQ(parse_loss("stable_bc"), Loss::kStableBC);
  EXPECT_EQ(to_string(Loss::kBC), "bc");
}

TEST(Trainer, APolicyWhoseActionsOverflowIsNotWritten) {
  // The reported case: --lr 1e20, one epoch. Every step's loss is finite, but
  // the last update leaves weights whose forward pass overflows.
  TempDir dir;
  const tasks::IntersectionTask task;
  auto c = task.train_config("stable_bc");
  c.seed = 1;
  c.trainer.epochs = 1;
  c.trainer.batch_size = 100;
  c.trainer.lr = 1e20;
  c.trainer.log_every = 0;
  c.out_dir = dir.path();
  EXPECT_THROW_WITH(run_training(c, task.collect(5, 1, nullptr), nullptr), TrainingDiverged,
                    "NaN or infinite", "training states");
  EXPECT_FALSE(std::filesystem::exists(dir.file("policy.pt")));
}

TEST(Trainer, DataBeyondFloatRangeNamesTheValue) {
  TempDir dir;
  auto data = small_data();
  data.x[2][1] = 1e39;  // finite in float64, infinite in the policy's float32
  EXPECT_THROW_WITH(run_training(stable_config(dir.path(), 1), data, nullptr), InputError,
                    "row 3 column 2", "1e+39", "float32");
}

TEST(Trainer, ResumeUnderAnotherNormalisationIsRefused) {
  TempDir dir;
  const auto data = small_data();
  auto first = stable_config(dir.path(), 2);
  first.normalization = InputNormalization::kNone;
  run_training(first, data, nullptr);
  auto other = stable_config(dir.path(), 4);
  other.normalization = InputNormalization::kData;
  other.resume = true;
  EXPECT_THROW_WITH(run_training(other, data, nullptr), InputError, "another configuration");
}

TEST(Trainer, RefusedResumeLeavesTheFolderConfigAlone) {
  TempDir dir;
  const auto data = small_data();
  run_training(stable_config(dir.path(), 2), data, nullptr);
  std::ifstream before_in(dir.file("config.json"));
  const std::string before{std::istreambuf_iterator<char>(before_in), {}};
  auto bc = stable_config(dir.path(), 2);
  bc.loss = training::Loss::kBC;
  bc.resume = true;
  EXPECT_THROW(run_training(bc, data, nullptr), InputError);
  std::ifstream after_in(dir.file("config.json"));
  const std::string after{std::istreambuf_iterator<char>(after_in), {}};
  EXPECT_EQ(before, after);
}

TEST(Trainer, ResumeWithFewerEpochsThanTheCheckpointIsRefused) {
  TempDir dir;
  const auto data = small_data();
  run_training(stable_config(dir.path(), 6), data, nullptr);
  auto shorter = stable_config(dir.path(), 3);
  shorter.resume = true;
  EXPECT_THROW_WITH(run_training(shorter, data, nullptr), InputError, "checkpoint is at epoch 6",
                    "3 epochs");
}

}  // namespace
}  // namespace stablebc::training
