#include <gtest/gtest.h>
#include <torch/torch.h>

#include "stablebc/datasets/rows_json.h"
#include "stablebc/common/error.h"
#include "tests/support/test_support.h"

namespace stablebc::datasets {
namespace {

using stablebc::testing::TempDir;
using stablebc::testing::write_file;

TEST(RowsJson, ImportsTheReferenceLayout) {
  TempDir dir;
  write_file(dir.file("d.json"), "[[1, 2, 3, 4, 0.5, -0.5], [5, 6, 7, 8, 0.25, 1e-3]]");
  const auto d = load_rows_json(dir.file("d.json"), {2, 2, 2, 0});
  ASSERT_EQ(d.size(), 2);
  EXPECT_EQ(d.x[1][1].item<double>(), 6.0);
  EXPECT_EQ(d.y[0][0].item<double>(), 3.0);
  EXPECT_EQ(d.u[1][1].item<double>(), 1e-3);
}

TEST(RowsJson, RoundTripIsExactAndGroupsEpisodes) {
  TempDir dir;
  torch::manual_seed(3);
  const auto d = make_dataset(torch::randn({40, 2}, torch::kFloat64), torch::randn({40, 2}, torch::kFloat64),
                              torch::randn({40, 2}, torch::kFloat64));
  save_rows_json(d, dir.file("d.json"));
  const auto back = load_rows_json(dir.file("d.json"), {2, 2, 2, 20});
  EXPECT_TRUE(torch::equal(back.x, d.x));
  EXPECT_TRUE(torch::equal(back.y, d.y));
  EXPECT_TRUE(torch::equal(back.u, d.u));
  EXPECT_EQ(back.num_episodes(), 2);
  EXPECT_EQ(back.episode[25], 1);
  EXPECT_EQ(back.t[25], 5);
}

TEST(RowsJson, ErrorsNameFileAndRow) {
  TempDir dir;
  const auto path = dir.file("d.json");
  write_file(path, "[[1, 2, 3], [1, 2]]");
  EXPECT_THROW_WITH(load_rows_json(path, {1, 1, 1, 0}), InputError, path, "row 2",
                    "has 2 values, expected nx+ny+nu = 3");
  write_file(path, "[[1, \"a\", 3]]");
  EXPECT_THROW_WITH(load_rows_json(path, {1, 1, 1, 0}), InputError, "row 1", "value 2 is not a number");
  write_file(path, "[]");
  EXPECT_THROW_WITH(load_rows_json(path, {1, 1, 1, 0}), InputError, "empty dataset");
  write_file(path, "{\"rows\": 1}");
  EXPECT_THROW_WITH(load_rows_json(path, {1, 1, 1, 0}), InputError, "expected a JSON list");
  write_file(path, "[[1, 2,");
  EXPECT_THROW_WITH(load_rows_json(path, {1, 1, 1, 0}), InputError, "invalid JSON");
  EXPECT_THROW_WITH(load_rows_json(dir.file("missing.json"), {1, 1, 1, 0}), InputError, "missing.json");
}

TEST(RowsJson, ADirectoryAndANumberBeyondDoubleNameTheFile) {
  stablebc::testing::TempDir dir;
  RowsJsonLayout layout;
  layout.nx = 1;
  layout.nu = 1;
  EXPECT_THROW_WITH(load_rows_json(dir.path(), layout), InputError, "is a directory");
  stablebc::testing::write_file(dir.file("big.json"), "[[1e400, 1]]");
  EXPECT_THROW_WITH(load_rows_json(dir.file("big.json"), layout), InputError, "big.json",
                    "out of range");
}

}  // namespace
}  // namespace stablebc::datasets
