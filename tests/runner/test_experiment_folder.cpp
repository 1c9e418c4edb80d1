// A results folder's one owner: its paths, its marker and its lock.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/experiment_folder.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
namespace fs = std::filesystem;

TEST(ExperimentFolder, OwnsEveryPathInsideIt) {
  const ExperimentFolder f("out");
  const RunKey key{"stable_bc", 5, 3};
  EXPECT_EQ(f.marker(), "out/experiment.json");
  EXPECT_EQ(f.run_dir(key), "out/runs/stable_bc/demos5_rep3");
  EXPECT_EQ(f.record_path(key), "out/runs/stable_bc/demos5_rep3.json");
  EXPECT_EQ(f.prepared_dir(key), "out/data/demos5_rep3_prepared");
  EXPECT_EQ(f.data_file("subject2.csv"), "out/data/subject2.csv");
  EXPECT_EQ(f.figure("intersection_vs_demos"), "out/figures/intersection_vs_demos.png");
  EXPECT_EQ(f.file("stability.csv"), "out/stability.csv");
  EXPECT_EQ(key.name(), "demos5_rep3");
}

TEST(ExperimentFolder, ClaimWritesTheMarkerAndRefusesAnotherGrid) {
  TempDir dir;
  const ExperimentFolder f(dir.file("exp"));
  GridSettings grid;
  grid.demos = {2, 5};
  grid.seed = 3;
  f.claim("intersection", grid);
  const auto back = f.read();
  EXPECT_EQ(back.task, "intersection");
  EXPECT_EQ(back.grid.demos, grid.demos);
  EXPECT_EQ(back.grid.seed, 3u);

  grid.demos = {2, 5, 10};  // more amounts: the same folder, the marker keeps the latest grid
  f.claim("intersection", grid);
  EXPECT_EQ(f.read().grid.demos, grid.demos);

  EXPECT_THROW_WITH(f.claim("quadrotor", grid), InputError, "task 'intersection'", "not 'quadrotor'");
  auto other = grid;
  other.seed = 4;
  EXPECT_THROW_WITH(f.claim("intersection", other), InputError, "--seed 3", "asks for 4", "another --out");
  other = grid;
  other.training = R"({"lr":0.01})";
  EXPECT_THROW_WITH(f.claim("intersection", other), InputError, "training settings", "0.01");
}

TEST(ExperimentFolder, ABadMarkerIsNamed) {
  TempDir dir;
  const ExperimentFolder f(dir.path());
  EXPECT_FALSE(f.has_marker());
  EXPECT_THROW_WITH(f.read(), InputError, f.marker(), "cannot open");
  stablebc::testing::write_file(f.marker(), "{not json");
  EXPECT_THROW_WITH(f.read(), InputError, f.marker(), "not JSON");
  stablebc::testing::write_file(f.marker(), R"({"reps": 2})");
  EXPECT_THROW_WITH(f.read(), InputError, f.marker(), "names no task");
  stablebc::testing::write_file(f.marker(), R"({"task": "juggling"})");
  EXPECT_THROW_WITH(f.read(), InputError, f.marker(), "juggling");
  stablebc::testing::write_file(f.marker(), R"({"task": "intersection", "training": {"seed": 1}})");
  EXPECT_THROW_WITH(f.read(), InputError, f.marker(), "'seed'");
  stablebc::testing::write_file(f.marker(), R"({"task": "intersection", "jobz": 2})");
  EXPECT_THROW_WITH(f.read(), InputError, f.marker(), "unknown key 'jobz'");
}

TEST(ExperimentFolder, OnlyAMissingEmptyOrOwnFolderCanBeClaimed) {
  TempDir dir;
  ExperimentFolder(dir.file("missing")).refuse_foreign();
  fs::create_directories(dir.file("empty"));
  ExperimentFolder(dir.file("empty")).refuse_foreign();
  stablebc::testing::write_file(dir.file("file"), "x");
  EXPECT_THROW_WITH(ExperimentFolder(dir.file("file")).refuse_foreign(), InputError, "is a file");
  fs::create_directories(dir.file("theirs"));
  stablebc::testing::write_file(dir.file("theirs/notes.txt"), "mine");
  EXPECT_THROW_WITH(ExperimentFolder(dir.file("theirs")).claim("intersection", GridSettings{}), InputError,
                    "not a stablebc results folder");
  EXPECT_FALSE(fs::exists(dir.file("theirs/experiment.json")));
}

TEST(ExperimentFolder, ItsLockRefusesASecondOwner) {
  TempDir dir;
  const ExperimentFolder f(dir.file("exp"));
  const auto held = f.lock("stablebc reproduce --task intersection", FolderLock::Mode::kExclusive);
  EXPECT_THROW_WITH(f.lock("another", FolderLock::Mode::kExclusive), InputError, "in use", "stablebc reproduce");
}

}  // namespace
}  // namespace stablebc::experiments
