// The report's table of the encoders behind a task's records, read from the
// autoencoder_report.json beside each encoder.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "stablebc/common/error.h"
#include "stablebc/reports/encoder_table.h"
#include "stablebc/training/autoencoder_report_file.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
using stablebc::testing::write_file;

RunRecord record(const std::string& alg, int64_t demos, int64_t rep, const std::string& encoder) {
  RunRecord r;
  r.task = "visual";
  r.key = {alg, demos, rep};
  r.config_json = encoder.empty() ? "{}" : "{\"encoder\": \"" + encoder + "\"}";
  return r;
}

void write_report(const TempDir& dir, const std::string& name, double train_mse, double train_hit, double test_mse,
                  double test_hit) {
  std::filesystem::create_directories(dir.file("data/" + name));
  training::write_autoencoder_report_file(dir.file("data/" + name + "/" + training::kAutoencoderReportFile),
                                          {4000, 100, 1000, train_mse, test_mse, train_hit, test_hit});
}

TEST(EncoderTable, AReportReadsBackAsWritten) {
  TempDir dir;
  const training::AutoencoderReportFile written{4000, 250, 1000, 0.3125, 110.25, 1.0, 0.431};
  training::write_autoencoder_report_file(dir.file("r.json"), written);
  const auto read = training::read_autoencoder_report_file(dir.file("r.json"));
  EXPECT_EQ(read.epochs, 4000);
  EXPECT_EQ(read.train_images, 250);
  EXPECT_EQ(read.test_images, 1000);
  EXPECT_EQ(read.train_mse, 0.3125);
  EXPECT_EQ(read.test_mse, 110.25);
  EXPECT_EQ(read.train_goal_pixel_hit, 1.0);
  EXPECT_EQ(read.test_goal_pixel_hit, 0.431);
}

TEST(EncoderTable, EachEncoderCountsOnceAndAmountsAreApart) {
  TempDir dir;
  write_report(dir, "demos100_rep0_prepared", 0.5, 1.0, 100, 0.2);
  write_report(dir, "demos100_rep1_prepared", 0.7, 1.0, 120, 0.3);
  write_report(dir, "demos500_rep0_prepared", 0.1, 1.0, 60, 0.7);
  // bc and stable_bc of a repetition share its encoder: read once.
  const std::vector<RunRecord> records = {
      record("bc", 100, 0, "data/demos100_rep0_prepared/autoencoder.pt"),
      record("stable_bc", 100, 0, "data/demos100_rep0_prepared/autoencoder.pt"),
      record("stable_bc", 100, 1, "data/demos100_rep1_prepared/autoencoder.pt"),
      record("bc", 500, 0, "data/demos500_rep0_prepared/autoencoder.pt"),
      record("bc", 500, 1, "data/demos500_rep1_prepared/autoencoder.pt"),  // its report is not there
  };
  const auto cells = encoder_cells(dir.path(), records);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].demos, 100);
  EXPECT_EQ(cells[0].encoders, 2u);
  EXPECT_EQ(cells[0].missing, 0u);
  EXPECT_NEAR(cells[0].train_mse, 0.6, 1e-9);
  EXPECT_NEAR(cells[0].test_mse, 110, 1e-9);
  EXPECT_NEAR(cells[0].test_mse_sem, 10, 1e-9);  // sd 14.14 / sqrt 2
  EXPECT_NEAR(cells[0].test_hit, 25, 1e-9);       // percent
  EXPECT_EQ(cells[1].encoders, 1u);
  EXPECT_EQ(cells[1].missing, 1u);
  EXPECT_NEAR(cells[1].test_hit, 70, 1e-9);
  const auto md = encoder_markdown("visual", "data points", cells);
  EXPECT_NE(md.find("| 100 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("not there: 1"), std::string::npos) << md;
}

TEST(EncoderTable, RecordsWithoutAnEncoderGiveNoSection) {
  TempDir dir;
  const auto cells = encoder_cells(dir.path(), {record("bc", 5, 0, "")});
  EXPECT_TRUE(cells.empty());
  EXPECT_EQ(encoder_markdown("intersection", "demonstrations", cells), "");
}

TEST(EncoderTable, ABadReportIsNamed) {
  TempDir dir;
  const auto records = std::vector<RunRecord>{record("bc", 100, 0, "data/e/autoencoder.pt")};
  std::filesystem::create_directories(dir.file("data/e"));
  const std::string path = dir.file("data/e/autoencoder_report.json");
  write_file(path, "{\"train_reconstruction_mse\": 1");
  EXPECT_THROW_WITH(encoder_cells(dir.path(), records), InputError, path, "not a JSON");
  write_file(path, "{\"train_reconstruction_mse\": 1, \"train_goal_pixel_hit\": 1.5, "
                   "\"test_reconstruction_mse\": 2, \"test_goal_pixel_hit\": 0.5}");
  EXPECT_THROW_WITH(encoder_cells(dir.path(), records), InputError, path, "train_goal_pixel_hit", "[0, 1]");
  write_file(path, "{\"train_reconstruction_mse\": 1, \"train_goal_pixel_hit\": 1}");
  EXPECT_THROW_WITH(encoder_cells(dir.path(), records), InputError, path, "test_reconstruction_mse", "missing");
}

}  // namespace
}  // namespace stablebc::experiments
