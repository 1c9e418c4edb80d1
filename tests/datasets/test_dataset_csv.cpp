#include <gtest/gtest.h>
#include <torch/torch.h>

#include "stablebc/datasets/csv_fields.h"
#include "stablebc/datasets/csv_format.h"
#include "stablebc/common/error.h"
#include "tests/support/test_support.h"

namespace stablebc::datasets {
namespace {

using stablebc::testing::TempDir;
using stablebc::testing::write_file;

Dataset random_dataset(int64_t n, int64_t nx, int64_t ny, int64_t nu) {
  torch::manual_seed(7);
  std::vector<int64_t> episode(n), t(n);
  for (int64_t i = 0; i < n; ++i) episode[i] = i / 5, t[i] = i % 5;
  // Values with full 53-bit mantissas and a wide range of exponents.
  auto scale = torch::pow(10.0, torch::randint(-12, 12, {n, 1}, torch::kFloat64));
  return make_dataset(torch::randn({n, nx}, torch::kFloat64) * scale,
                      torch::randn({n, ny}, torch::kFloat64), torch::randn({n, nu}, torch::kFloat64),
                      episode, t);
}

TEST(DatasetCsv, SaveLoadRoundTripIsExact) {
  TempDir dir;
  const auto d = random_dataset(23, 2, 3, 2);
  save_csv(d, dir.file("d.csv"));
  const auto back = load_csv(dir.file("d.csv"));
  EXPECT_TRUE(torch::equal(back.x, d.x));
  EXPECT_TRUE(torch::equal(back.y, d.y));
  EXPECT_TRUE(torch::equal(back.u, d.u));
  EXPECT_EQ(back.episode, d.episode);
  EXPECT_EQ(back.t, d.t);
}

TEST(DatasetCsv, EmptyYRoundTrips) {
  TempDir dir;
  const auto d = random_dataset(4, 6, 0, 3);
  save_csv(d, dir.file("d.csv"));
  const auto back = load_csv(dir.file("d.csv"));
  EXPECT_EQ(back.ny(), 0);
  EXPECT_TRUE(torch::equal(back.x, d.x));
}

TEST(DatasetCsv, ColumnsInAnyOrderCommentsAndOptionalEpisode) {
  TempDir dir;
  write_file(dir.file("d.csv"),
             "# a comment\n"
             "u1,x1,u0,y0,x0\n"
             "\n"
             "1,2,3,4,5\n"
             "# another\n"
             "6,7,8,9,10\n");
  const auto d = load_csv(dir.file("d.csv"));
  ASSERT_EQ(d.size(), 2);
  EXPECT_EQ(d.x[0][0].item<double>(), 5.0);
  EXPECT_EQ(d.x[0][1].item<double>(), 2.0);
  EXPECT_EQ(d.u[1][0].item<double>(), 8.0);
  EXPECT_EQ(d.u[1][1].item<double>(), 6.0);
  EXPECT_EQ(d.y[1][0].item<double>(), 9.0);
  // Without an episode column every row is its own episode.
  EXPECT_EQ(d.num_episodes(), 2);
}

struct BadCase {
  const char* name;
  const char* text;
  std::vector<std::string> message_parts;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class DatasetCsvErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(DatasetCsvErrors, NamesFileLineAndColumn) {
  TempDir dir;
  const auto path = dir.file("bad.csv");
  write_file(path, GetParam().text);
  try {
    load_csv(path, {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    for (const auto& part : GetParam().message_parts)
      EXPECT_NE(msg.find(part), std::string::npos) << "'" << msg << "' lacks '" << part << "'";
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Loader, DatasetCsvErrors,
    ::testing::Values(
        BadCase{"ragged", "episode,t,x0,u0\n0,0,1,2\n0,1,1\n", {":3", "expected 4 fields", "found 3"}},
        BadCase{"not_a_number", "x0,u0\n1,abc\n", {":2", "column 2", "'abc' is not a number"}},
        BadCase{"nan", "x0,u0\n1,2\nnan,2\n", {":3", "column 1", "not finite"}},
        BadCase{"inf", "x0,u0\n1,-inf\n", {":2", "column 2", "not finite"}},
        BadCase{"overflow", "x0,u0\n1,1e999\n", {":2", "not finite"}},
        BadCase{"empty_field", "x0,u0\n1,\n", {":2", "column 2", "empty field"}},
        BadCase{"no_rows", "# only a header\nx0,u0\n", {"empty dataset"}},
        BadCase{"empty_file", "", {"empty file"}},
        BadCase{"gap", "x0,x2,u0\n1,2,3\n", {":1", "column x1 is missing"}},
        BadCase{"no_zero", "x1,u0\n1,2\n", {"column x0 is missing"}},
        BadCase{"unknown_column", "x0,speed,u0\n1,2,3\n", {":1", "column 2", "unknown column 'speed'"}},
        BadCase{"leading_zero", "x0,x01,u0\n1,2,3\n", {"unknown column 'x01'"}},
        BadCase{"duplicate", "x0,x0,u0\n1,2,3\n", {"duplicate column 'x0'"}},
        BadCase{"no_actions", "x0,y0\n1,2\n", {"no u (action) columns"}},
        BadCase{"episode_not_integer", "episode,x0,u0\n1.5,2,3\n", {":2", "column 1", "not an integer"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(DatasetCsv, MissingFileIsNamed) {
  EXPECT_THROW_WITH(load_csv("/nonexistent/demos.csv"), InputError, "/nonexistent/demos.csv",
                    "cannot open");
}

TEST(DatasetCsv, WrongDimensionsAreReported) {
  TempDir dir;
  write_file(dir.file("d.csv"), "x0,x1,x2,u0,u1\n1,2,3,4,5\n");
  CsvLoadOptions opt;
  opt.expect_nx = 2;
  EXPECT_THROW_WITH(load_csv(dir.file("d.csv"), opt), InputError, "has 3 x columns, expected 2");
  opt.expect_nx = 3;
  opt.expect_nu = 3;
  EXPECT_THROW_WITH(load_csv(dir.file("d.csv"), opt), InputError, "has 2 u columns, expected 3");
}

TEST(DatasetCsv, ActionsOptionalForPrediction) {
  TempDir dir;
  write_file(dir.file("d.csv"), "x0,y0\n1,2\n");
  CsvLoadOptions opt;
  opt.require_actions = false;
  const auto d = load_csv(dir.file("d.csv"), opt);
  EXPECT_EQ(d.nu(), 0);
  EXPECT_EQ(d.size(), 1);
}

TEST(DatasetCsv, OwnLayoutMapsNamedColumnsAndIgnoresTheRest) {
  TempDir dir;
  write_file(dir.file("log.csv"),
             "stamp,run,pos_x,pos_y,goal,cmd,battery\n"
             "0.0,3,1.5,2.5,9,0.25,12.1\n"
             "0.1,3,1.6,2.6,9,0.5,12.0\n"
             "0.0,4,-1,-2,8,0.75,11.9\n");
  CsvLoadOptions options;
  options.columns.x = {"pos_y", "pos_x"};  // order as named, not as in the file
  options.columns.y = {"goal"};
  options.columns.u = {"cmd"};
  options.columns.episode = "run";
  const auto d = load_csv(dir.file("log.csv"), options);
  ASSERT_EQ(d.size(), 3);
  ASSERT_EQ(d.nx(), 2);
  EXPECT_EQ(d.x[1][0].item<double>(), 2.6);
  EXPECT_EQ(d.x[1][1].item<double>(), 1.6);
  EXPECT_EQ(d.y[2][0].item<double>(), 8.0);
  EXPECT_EQ(d.u[0][0].item<double>(), 0.25);
  EXPECT_EQ(d.episode, (std::vector<int64_t>{3, 3, 4}));
  EXPECT_EQ(d.t, (std::vector<int64_t>{0, 0, 0}));
  EXPECT_EQ(d.num_episodes(), 2);
}

TEST(DatasetCsv, OwnLayoutNamesAMissingColumnAndABadValue) {
  TempDir dir;
  write_file(dir.file("log.csv"), "a,b,c\n1,2,3\n4,oops,6\n");
  CsvLoadOptions options;
  options.columns.x = {"a"};
  options.columns.u = {"speed"};
  EXPECT_THROW_WITH(load_csv(dir.file("log.csv"), options), InputError, "log.csv:1:",
                    "no column 'speed'", "it has: a, b, c");
  options.columns.u = {"b"};
  EXPECT_THROW_WITH(load_csv(dir.file("log.csv"), options), InputError, "log.csv:3:",
                    "'oops' is not a number");
  options.columns.x.clear();
  EXPECT_THROW_WITH(load_csv(dir.file("log.csv"), options), InputError, "no x column");
}

TEST(DatasetCsv, ByteOrderMarkAndOldMacLineEndsLoad) {
  TempDir dir;
  write_file(dir.file("bom.csv"), "\xEF\xBB\xBFx0,u0\n1,2\n");
  EXPECT_EQ(load_csv(dir.file("bom.csv")).size(), 1);
  write_file(dir.file("cr.csv"), "x0,u0\r1,2\r3,4\r");
  const auto d = load_csv(dir.file("cr.csv"));
  ASSERT_EQ(d.size(), 2);
  EXPECT_EQ(d.u[1][0].item<double>(), 4.0);
}

// The reader counts its rows before it parses them (its tensors are made
// once, at their size): every kind of line that holds no row must be skipped
// by the count as by the parse, and every row counted.
TEST(DatasetCsv, RowsAmongBlankCommentAndWindowsLinesAreAllRead) {
  TempDir dir;
  write_file(dir.file("mixed.csv"),
             "  # indented comment\r\n"
             "x0,x1,u0\r\n"
             " \t \r\n"
             "1,2,3\r\n"
             "\t# tab-indented comment\n"
             "\n"
             "  4 , 5 ,6\n"
             "7,8,9");  // no final line end
  const auto d = load_csv(dir.file("mixed.csv"));
  ASSERT_EQ(d.size(), 3);
  EXPECT_TRUE(torch::equal(d.x, torch::tensor({1.0, 2.0, 4.0, 5.0, 7.0, 8.0}, torch::kFloat64).view({3, 2})));
  EXPECT_TRUE(torch::equal(d.u, torch::tensor({3.0, 6.0, 9.0}, torch::kFloat64).view({3, 1})));
  write_file(dir.file("header_only.csv"), "# nothing yet\nx0,u0\n\n# still nothing\n");
  EXPECT_THROW_WITH(load_csv(dir.file("header_only.csv")), InputError, "header_only.csv", "no data rows");
}

TEST(CsvFields, SplitsOnEveryCommaAndTrimsEachField) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_fields("a, b ,c"), (V{"a", "b", "c"}));
  EXPECT_EQ(split_fields("a,b,"), (V{"a", "b", ""}));
  EXPECT_EQ(split_fields(","), (V{"", ""}));
  EXPECT_EQ(split_fields(" x\r"), (V{"x"}));
  EXPECT_EQ(split_fields(""), V{});
}

TEST(DatasetCsv, SubnormalNumbersAreValues) {
  TempDir dir;
  write_file(dir.file("tiny.csv"), "x0,u0\n1e-320,2\n");
  EXPECT_EQ(load_csv(dir.file("tiny.csv")).x[0][0].item<double>(), 1e-320);
  write_file(dir.file("huge.csv"), "x0,u0\n1e400,2\n");
  EXPECT_THROW_WITH(load_csv(dir.file("huge.csv")), InputError, "huge.csv:2", "not finite");
}

TEST(DatasetCsv, MessagesShowControlBytesAndCutLongFields) {
  TempDir dir;
  write_file(dir.file("nul.csv"), std::string("x0,u0\n1,a\0b\n", 12));
  EXPECT_THROW_WITH(load_csv(dir.file("nul.csv")), InputError, "nul.csv:2", "'a\\x00b' is not a number");
  write_file(dir.file("long.csv"), "x0,u0\n1," + std::string(100000, 'z') + "\n");
  try {
    load_csv(dir.file("long.csv"));
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
    EXPECT_NE(std::string(e.what()).find("(100000 characters)"), std::string::npos) << e.what();
  }
  EXPECT_THROW_WITH(load_csv(dir.path()), InputError, "is a directory");
}

}  // namespace
}  // namespace stablebc::datasets
