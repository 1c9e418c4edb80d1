#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/models/autoencoder.h"
#include "stablebc/models/policy.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/error.h"
#include "stablebc/envs/point_mass.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/tasks/visual_task.h"
#include "tests/support/small_grid.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;

TEST(PointMass, GoalImageLightsThePixelAtTheRoundedGoal) {
  envs::PointMassConfig c;
  const auto img = envs::goal_image(c, {3.4, -7.6});
  ASSERT_EQ(img.rows, 21);
  ASSERT_EQ(img.cols, 21);
  EXPECT_EQ(img.at<uint8_t>(13, 2), 255);  // row = first coordinate
  std::vector<double> pixels(441);
  envs::image_pixels(img, pixels.data());
  double sum = 0;
  for (double v : pixels) sum += v;
  EXPECT_EQ(sum, 255.0);
  EXPECT_EQ(pixels[13 * 21 + 2], 255.0);
  const auto edge = envs::goal_image(c, {10.0, -10.0});
  EXPECT_EQ(edge.at<uint8_t>(20, 0), 255);
}

TEST(PointMass, ExpertStepsAtMostOneTowardsTheGoal) {
  envs::PointMassConfig c;
  const auto far = envs::expert_action(c, {0, 0}, {3, 4});
  EXPECT_NEAR(far[0], 0.6, 1e-12);
  EXPECT_NEAR(far[1], 0.8, 1e-12);
  const auto near = envs::expert_action(c, {1, 1}, {1.5, 0.5});
  EXPECT_NEAR(near[0], 0.5, 1e-12);
  EXPECT_NEAR(near[1], -0.5, 1e-12);
  const auto nan = envs::clip_step(c, {NAN, 1.0});
  EXPECT_EQ(nan[0], 0.0);
}

TEST(Autoencoder, SavesLoadsAndRefusesOtherFiles) {
  TempDir dir;
  models::Autoencoder ae(models::AutoencoderOptions(441).hidden({32, 16}).latent(4));
  ae->reset_parameters(3);
  models::save_autoencoder(ae, dir.file("ae.pt"));
  auto back = models::load_autoencoder(dir.file("ae.pt"));
  auto pixels = torch::rand({5, 441}) * 255;
  EXPECT_TRUE(torch::allclose(ae->forward(pixels), back->forward(pixels)));
  EXPECT_EQ(back->options().latent(), 4);
  EXPECT_THROW_WITH(models::load_autoencoder(dir.file("none.pt")), InputError, "none.pt", "not found");
  stablebc::testing::write_file(dir.file("junk.pt"), "not a model");
  EXPECT_THROW_WITH(models::load_autoencoder(dir.file("junk.pt")), InputError, "junk.pt", "not a zip archive");
}

TEST(Autoencoder, ExportedPolicyContainsTheEncoder) {
  TempDir dir;
  models::Autoencoder ae(models::AutoencoderOptions(441).hidden({32, 16}).latent(4));
  ae->reset_parameters(3);
  models::Policy policy(models::PolicyOptions(2, 4, 2).hidden({8}));
  policy->reset_parameters(models::make_generator(4));
  policy->set_input_normalization(torch::zeros({6}), torch::tensor({10.0, 10.0, 1.0, 1.0, 1.0, 1.0}));
  models::export_policy(policy, {"bc", "single_integrator", "visual", ae.get()}, dir.file("p.pt"));
  models::ExportedPolicy exported(dir.file("p.pt"));
  EXPECT_EQ(exported.info().ny, 441);
  envs::PointMassConfig c;
  std::vector<double> px(441);
  envs::image_pixels(envs::goal_image(c, {2, -3}), px.data());
  auto pixels = torch::tensor(px).to(torch::kFloat32).reshape({1, 441});
  auto x = torch::tensor({{1.5f, -2.0f}});
  torch::NoGradGuard g;
  const auto expected = policy->forward(torch::cat({x, ae->encode(pixels)}, 1));
  EXPECT_TRUE(stablebc::testing::all_close(exported.forward(torch::cat({x, pixels}, 1)), expected, 1e-5));
}

tasks::VisualTask small_task() {
  tasks::VisualTaskConfig c;
  c.autoencoder.epochs = 2;
  c.autoencoder_test_images = 20;
  return tasks::VisualTask(c);
}

TEST(VisualTask, BadDataAndForeignPoliciesGetClearErrors) {
  TempDir dir;
  const auto task = small_task();
  auto data = task.collect(4, 1, nullptr);
  EXPECT_EQ(data.ny(), 441);
  EXPECT_NO_THROW(task.validate_data(data, "d.csv"));
  data.y.index_put_({2, 7}, 300.0);
  EXPECT_THROW_WITH(task.validate_data(data, "d.csv"), InputError, "d.csv", "row 3", "y7", "300",
                    "outside 0..255");
  // 440 image columns: the loader names the expected count
  std::string csv = "x0,x1";
  for (int k = 0; k < 440; ++k) csv += ",y" + std::to_string(k);
  csv += ",u0,u1\n0,0";
  for (int k = 0; k < 440; ++k) csv += ",0";
  csv += ",0,0\n";
  stablebc::testing::write_file(dir.file("short.csv"), csv);
  EXPECT_THROW_WITH(datasets::load_csv(dir.file("short.csv"), task.csv_options()), InputError, "short.csv", "441");
  // a policy of another task: other dimensions, or the same ones under another task's name
  models::Policy other(models::PolicyOptions(2, 2, 2).hidden({4}));
  models::export_policy(other, {"bc", "single_integrator", "intersection"}, dir.file("other.pt"));
  models::ExportedPolicy exported(dir.file("other.pt"));
  EXPECT_THROW_WITH(task.evaluate(exported, {}), InputError, "other.pt", "ny=2", "expected nx=2, ny=441");
  models::Policy same(models::PolicyOptions(2, 441, 2).hidden({4}));
  models::export_policy(same, {"bc", "single_integrator", "intersection"}, dir.file("same.pt"));
  models::ExportedPolicy renamed(dir.file("same.pt"));
  EXPECT_THROW_WITH(task.evaluate(renamed, {}), InputError, "same.pt", "task 'intersection'", "not 'visual'");
}

TEST(VisualTask, TrainsTheAutoencoderOnceAndReproducesEndToEnd) {
  TempDir dir;
  const auto task = small_task();
  const auto data = task.collect(30, 2, nullptr);
  auto config = task.train_config("stable_bc");
  config.seed = 1;
  task.prepare(config, data, dir.file("work"), nullptr);
  EXPECT_EQ(config.encoder_path, dir.file("work/autoencoder.pt"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("work/autoencoder_report.json")));
  const auto stamp = std::filesystem::last_write_time(config.encoder_path);
  auto again = task.train_config("bc");
  std::ostringstream log;
  task.prepare(again, data, dir.file("work"), &log);
  EXPECT_NE(log.str().find("reusing"), std::string::npos);
  EXPECT_EQ(std::filesystem::last_write_time(config.encoder_path), stamp);

  auto o = stablebc::testing::small_grid(dir.file("exp"));
  o.demos = {20, 30};
  o.reps = 1;
  o.rollouts = 10;
  o.epochs = 2;
  const auto records = experiments::reproduce(task, o, log);
  ASSERT_EQ(records.size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/data/demos20_rep0_prepared/autoencoder.pt"));
  for (const auto& r : records) {
    EXPECT_GT(r.tests.at(1).mean, 0.0);
    EXPECT_EQ(r.tests.at(1).n, 10);
  }
  models::ExportedPolicy policy(o.out_dir + "/runs/stable_bc/demos20_rep0/policy.pt");
  EXPECT_EQ(policy.info().ny, 441);
  EXPECT_EQ(policy.info().task, "visual");
}

}  // namespace
}  // namespace stablebc
