// The one dataset loader on HDF5 files: the three layouts as h5py writes them
// (tests/sources/make_hdf5_fixtures.py, run once per test binary), the bad
// files each with its message, training parity with CSV, and the robomimic
// writer's round trip on every task's demonstrations.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/datasets/csv_format.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/tasks/task.h"
#include "stablebc/training/train_run.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using sources::DataSource;
using sources::Format;
using sources::load_data;
using testing::TempDir;

// The fixtures, written once by h5py.
class Hdf5Files : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const std::string script = std::string(STABLEBC_SOURCE_DIR) + "/tests/sources/make_hdf5_fixtures.py";
    const std::string cmd = std::string(STABLEBC_PYTHON) + " " + script + " " + dir_->path() + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << " failed: is python3-h5py installed (scripts/setup.sh)?";
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string file(const std::string& name) { return dir_->file(name); }

  static DataSource source(const std::string& name, const std::string& x = "", const std::string& y = "",
                           const std::string& u = "") {
    DataSource s;
    s.path = file(name);
    s.x = x, s.y = y, s.u = u;
    return s;
  }
  static DataSource robomimic(const std::string& name = "robomimic.hdf5",
                              const std::string& x = "obs/robot0_joint_pos") {
    return source(name, x, "obs/object", "actions");
  }

  static void expect_same(const datasets::Dataset& a, const datasets::Dataset& b) {
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(torch::equal(a.x, b.x));
    EXPECT_TRUE(torch::equal(a.y, b.y));
    EXPECT_TRUE(torch::equal(a.u, b.u));
    EXPECT_EQ(a.episode, b.episode);
    EXPECT_EQ(a.t, b.t);
  }

  static TempDir* dir_;
};
TempDir* Hdf5Files::dir_ = nullptr;

TEST_F(Hdf5Files, RobomimicLoadsWhatH5pyWroteInDemoNumberOrder) {
  const auto loaded = load_data(robomimic());
  EXPECT_EQ(loaded.format, Format::kRobomimic);
  EXPECT_EQ(loaded.data.num_episodes(), 12);
  EXPECT_EQ(loaded.data.nx(), 7);
  EXPECT_EQ(loaded.data.ny(), 3);  // float32 in the file, exact as float64
  expect_same(loaded.data, datasets::load_csv(file("robomimic.csv")));
  // The file's metadata and the keys go with the data.
  const auto origin = nlohmann::json::parse(loaded.origin_json);
  EXPECT_EQ(origin["format"], "robomimic");
  EXPECT_EQ(origin["env_args"]["env_name"], "Lift");
  EXPECT_EQ(origin["x"][0], "obs/robot0_joint_pos");
  EXPECT_EQ(origin["demo_names"][2], "demo_2");
  EXPECT_EQ(origin["demo_names"][10], "demo_10");
}

TEST_F(Hdf5Files, RobomimicFilterAndCountTakeTheListedFirstDemos) {
  auto s = robomimic();
  s.filter = "train";
  expect_same(load_data(s).data, datasets::load_csv(file("robomimic_train.csv")));
  s = robomimic();
  s.demos = 3;
  expect_same(load_data(s).data, datasets::load_csv(file("robomimic_first3.csv")));
  s.demos = 13;
  EXPECT_THROW_WITH(load_data(s), InputError, "13 demonstrations requested, the file has 12");
  s = robomimic();
  s.filter = "nope";
  EXPECT_THROW_WITH(load_data(s), InputError, "no filter mask/nope", "train, valid");
}

TEST_F(Hdf5Files, D4rlSplitsAtTerminalsAndTimeoutsAndTakesColumnRanges) {
  auto s = source("d4rl.hdf5", "observations[0:5]", "observations[5:]", "actions");
  const auto loaded = load_data(s);
  EXPECT_EQ(loaded.format, Format::kD4rl);
  EXPECT_EQ(loaded.data.num_episodes(), 5);  // 4 ends and the rows after the last one
  expect_same(loaded.data, datasets::load_csv(file("d4rl.csv")));
  s.demos = 2;
  const auto two = load_data(s).data;
  EXPECT_EQ(two.size(), 50);  // rows 0..17 and 18..49
  EXPECT_THROW_WITH(load_data(source("bad_no_ends.hdf5")), InputError, "bad_no_ends.hdf5",
                    "no terminals or timeouts", "observations");
}

TEST_F(Hdf5Files, MinariDropsTheObservationAfterTheLastAction) {
  const auto loaded = load_data(source("minari.hdf5"));
  EXPECT_EQ(loaded.format, Format::kMinari);
  EXPECT_EQ(loaded.data.num_episodes(), 11);
  expect_same(loaded.data, datasets::load_csv(file("minari.csv")));
}

TEST_F(Hdf5Files, ATasksDimensionsAreChecked) {
  datasets::CsvLoadOptions two;
  two.expect_nx = 2;
  EXPECT_THROW_WITH(load_data(robomimic(), two), InputError, "x has 7 columns", "obs/robot0_joint_pos",
                    "expected 2");
}

TEST_F(Hdf5Files, BadFilesGiveOneLineNamingTheFileAndTheDataset) {
  struct Case {
    DataSource source;
    std::vector<std::string> parts;
  };
  auto with_format = [](DataSource s, Format f) {
    s.format = f;
    return s;
  };
  const std::vector<Case> cases = {
      {source("missing.hdf5"), {"missing.hdf5", "no such file"}},
      {source("bad_not_hdf5.hdf5"), {"bad_not_hdf5.hdf5", "not an HDF5 file"}},
      {with_format(source("bad_not_hdf5.hdf5"), Format::kRobomimic), {"not an HDF5 file"}},
      {robomimic("bad_truncated.hdf5"), {"bad_truncated.hdf5"}},
      {robomimic("robomimic.hdf5", "obs/nope"), {"no dataset data/demo_0/obs/nope", "robot0_joint_pos"}},
      {robomimic("robomimic.hdf5", "obs/pose3d"), {"data/demo_0/obs/pose3d", "shape [5, 2, 2]"}},
      {robomimic("robomimic.hdf5", "obs/agentview_image"), {"obs/agentview_image", "integer"}},
      {robomimic("robomimic.hdf5", "obs/robot0_gripper_qpos"), {"obs/robot0_gripper_qpos", "integer"}},
      {robomimic("robomimic.hdf5", "obs/contact"), {"obs/contact", "bool"}},
      {robomimic("robomimic.hdf5", "obs/label"), {"obs/label", "string"}},
      {robomimic("robomimic.hdf5", "obs/compound"), {"obs/compound", "compound"}},
      {robomimic("robomimic.hdf5", "obs/ragged"), {"obs/ragged", "variable-length"}},
      {robomimic("robomimic.hdf5", "obs"), {"data/demo_0/obs is a group", "robot0_joint_pos"}},
      {robomimic("robomimic.hdf5", "obs/robot0_joint_pos[0:9]"), {"columns [0:9] of a dataset of 7 columns"}},
      {robomimic("bad_short_actions.hdf5"),
       {"data/demo_1/obs/robot0_joint_pos has 8 rows but data/demo_1/actions has 7"}},
      {robomimic("bad_nan.hdf5"), {"data/demo_3/obs/robot0_joint_pos", "row 4, column 2 is nan", "demo_3"}},
      {robomimic("bad_inf.hdf5"), {"data/demo_3/obs/object", "row 1, column 0 is inf", "step 1"}},
      {robomimic("bad_zero_demos.hdf5"), {"bad_zero_demos.hdf5", "zero demonstrations"}},
      {robomimic("bad_zero_steps.hdf5"), {"data/demo_2 has zero steps"}},
      {source("bad_absurd.hdf5"), {"bad_absurd.hdf5", "terminals", "GB, more than half"}},
      {source("d4rl.hdf5", "infos"), {"infos is a group", "goal, qpos"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.source.path + " --x " + c.source.x);
    try {
      load_data(c.source);
      ADD_FAILURE() << "loaded";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      for (const auto& p : c.parts) EXPECT_NE(what.find(p), std::string::npos) << what << " lacks " << p;
    }
  }
  // A robomimic file needs the robot state's keys, and lists the ones it has.
  EXPECT_THROW_WITH(load_data(source("robomimic.hdf5")), UsageError, "needs --x", "robot0_joint_pos");
  EXPECT_THROW_WITH(sources::parse_keys("observations[1"), UsageError, "column range");
  EXPECT_THROW_WITH(sources::parse_keys("a,,b"), UsageError, "empty key");
  EXPECT_THROW_WITH(sources::parse_keys("a[3:1]"), UsageError, "empty column range");
  auto csv = source("robomimic.csv", "obs/a");
  EXPECT_THROW_WITH(load_data(csv), UsageError, "for HDF5 files");
  auto filtered = source("d4rl.hdf5");
  filtered.filter = "train";
  EXPECT_THROW_WITH(load_data(filtered), UsageError, "--filter is for robomimic");
}

TEST_F(Hdf5Files, StableBcTrainsToTheSameLossAsFromTheEquivalentCsv) {
  const std::vector<std::pair<DataSource, std::string>> layouts = {
      {robomimic(), "robomimic.csv"},
      {source("d4rl.hdf5", "observations[0:5]", "observations[5:]", "actions"), "d4rl.csv"},
      {source("minari.hdf5"), "minari.csv"}};
  for (const auto& [s, csv] : layouts) {
    SCOPED_TRACE(csv);
    TempDir a, b;
    training::TrainRunConfig c;
    c.loss = training::Loss::kStableBC;
    c.hidden = {16, 16};
    c.seed = 5;
    c.trainer.epochs = 6;
    c.trainer.log_every = 0;
    auto from_h5 = c, from_csv = c;
    from_h5.out_dir = a.path();
    from_csv.out_dir = b.path();
    const auto loaded = load_data(s);
    from_h5.data_origin = loaded.origin_json;
    const auto r1 = training::run_training(from_h5, loaded.data, nullptr);
    const auto r2 = training::run_training(from_csv, datasets::load_csv(file(csv)), nullptr);
    EXPECT_EQ(r1.history.back().total, r2.history.back().total);
    EXPECT_GT(r1.history.back().total, 0.0);
    // The run's config.json says what it was trained on.
    const auto config = testing::read_json(a.file("config.json"));
    EXPECT_EQ(config["data"]["file"], s.path);
    EXPECT_FALSE(testing::read_json(b.file("config.json")).contains("data"));
  }
}

TEST_F(Hdf5Files, ConfigFileWithItsDataBlockReadsBack) {
  TempDir out;
  training::TrainRunConfig c;
  c.trainer.epochs = 2;
  c.trainer.log_every = 0;
  c.out_dir = out.path();
  const auto loaded = load_data(robomimic());
  c.data_origin = loaded.origin_json;
  training::run_training(c, loaded.data, nullptr);
  training::TrainRunConfig again;
  EXPECT_NO_THROW(training::apply_config_json(again, read_text_file(out.file("config.json")), "config.json"));
  EXPECT_TRUE(again.data_origin.empty());  // the data's record, not a setting
}

// collect -> robomimic -> load gives the dataset back bit for bit, for every task.
TEST(RobomimicWriter, RoundTripOfEveryTasksDemonstrations) {
  for (const auto& name : tasks::task_list()) {
    SCOPED_TRACE(name);
    const auto task = tasks::make_task(name);
    const auto* subjects = task->subject_recordings();
    const auto data = subjects ? subjects->record_subject(0, 8, 3, nullptr)
                               : task->collect(name == "quadrotor" ? 1 : 3, 3, nullptr);
    TempDir dir;
    sources::RobomimicNames names;
    names.x_key = task->info().x_name;
    names.y_key = task->info().y_name;
    names.env_name = name;
    sources::save_robomimic(data, names, dir.file("demos.hdf5"));
    DataSource s;
    s.path = dir.file("demos.hdf5");
    const auto back = load_data(s, task->csv_options());  // the file names its own keys
    EXPECT_EQ(back.format, Format::kRobomimic);
    ASSERT_EQ(back.data.size(), data.size());
    EXPECT_TRUE(torch::equal(back.data.x, data.x));
    EXPECT_TRUE(torch::equal(back.data.y, data.y));
    EXPECT_TRUE(torch::equal(back.data.u, data.u));
    EXPECT_EQ(back.data.episode, data.episode);
    EXPECT_EQ(back.data.t, data.t);
    EXPECT_EQ(nlohmann::json::parse(back.origin_json)["env_args"]["env_name"], name);
    // Nothing but the file is left in the folder (written atomically).
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
  }
}

TEST(RobomimicWriter, AFailedWriteLeavesNoFile) {
  const auto data = datasets::make_dataset(torch::ones({3, 2}), torch::Tensor(), torch::ones({3, 1}));
  TempDir dir;
  testing::write_file(dir.file("a_file"), "not a folder");
  EXPECT_THROW_WITH(sources::save_robomimic(data, {}, dir.file("a_file/x.hdf5")), InputError, "a_file");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

}  // namespace
}  // namespace stablebc
