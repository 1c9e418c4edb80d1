// Figures reach paths a user may type, quotes included; a figure gnuplot did
// not finish never replaces a good one, and the error says why.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/plot/gnuplot.h"
#include "tests/support/test_support.h"

namespace stablebc::plot {
namespace {

TEST(Gnuplot, APathWithAQuoteGetsItsFigureAndNoLeftovers) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  stablebc::testing::TempDir dir;
  const std::string png = dir.file("it's a plot.png");
  render_png(png, datablock("D", "0 0\n1 1\n") + "plot $D with lines\n", 200, 150);
  EXPECT_TRUE(std::filesystem::exists(png));
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);  // no .gp, .log or temporary left behind
}

// PATH set to one folder holding a stand-in gnuplot for the test's length
// (whose scripts call other programs by their full paths).
class FakeGnuplot : public ::testing::Test {
 protected:
  void install(const std::string& body) {
    stablebc::testing::write_file(bin_.file("gnuplot"), "#!/bin/sh\n" + body);
    std::filesystem::permissions(bin_.file("gnuplot"), std::filesystem::perms::owner_all);
  }
  void SetUp() override {
    const char* p = std::getenv("PATH");
    old_path_ = p ? p : "";
    ::setenv("PATH", bin_.path().c_str(), 1);  // alone: /bin and /usr/bin hold the real gnuplot
  }
  void TearDown() override { ::setenv("PATH", old_path_.c_str(), 1); }
  // Where the script asks gnuplot to write: the line "set output '...'" of its argument.
  static constexpr const char* kOutput = "out=$(/usr/bin/sed -n \"s/^set output '\\(.*\\)'$/\\1/p\" \"$1\")\n";
  stablebc::testing::TempDir bin_, dir_;
  std::string old_path_;
};

TEST_F(FakeGnuplot, ATruncatedPngKeepsTheOldFigureAndSaysSo) {
  const std::string png = dir_.file("f.png");
  stablebc::testing::write_file(png, "the good figure");
  install(std::string(kOutput) + "printf '\\211PNG\\r\\n\\032\\nhalf a figure' > \"$out\"\nexit 0\n");
  EXPECT_THROW_WITH(render_png(png, "plot x\n", 200, 150), InputError, "f.png: gnuplot failed: it wrote a truncated PNG",
                    "no IEND chunk", "the old figure is kept");
  EXPECT_EQ(read_text_file(png), "the good figure");
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_.path())) ++files;
  EXPECT_EQ(files, 1u);  // the truncated temporary, its script and log removed
}

TEST_F(FakeGnuplot, AFailureIsItsFirstErrorLineOrItsExitInWords) {
  const std::string png = dir_.file("f.png");
  install("echo '         ^' >&2\necho 'line 3: undefined variable: z' >&2\nexit 1\n");
  EXPECT_THROW_WITH(render_png(png, "plot z\n", 200, 150), InputError, "gnuplot failed: line 3: undefined variable: z");
  install("exit 3\n");
  EXPECT_THROW_WITH(render_png(png, "plot x\n", 200, 150), InputError, "gnuplot failed: exit code 3");
  install("kill -TERM $$\n");
  EXPECT_THROW_WITH(render_png(png, "plot x\n", 200, 150), InputError, "gnuplot failed: ", "killed by signal Terminated");
  install(std::string(kOutput) + "exit 0\n");
  EXPECT_THROW_WITH(render_png(png, "plot x\n", 200, 150), InputError, "gnuplot failed: it wrote no PNG");
  EXPECT_FALSE(std::filesystem::exists(png));
  // A gnuplot that cannot be started: said so, and its script and log removed too.
  stablebc::testing::write_file(bin_.file("gnuplot"), "#!/nonexistent/interpreter\n");
  EXPECT_THROW_WITH(render_png(png, "plot x\n", 200, 150), InputError, "cannot run gnuplot (No such file");
  EXPECT_TRUE(std::filesystem::is_empty(dir_.path()));
  std::filesystem::remove(bin_.file("gnuplot"));
  EXPECT_THROW_WITH(render_png(png, "plot x\n", 200, 150), InputError, "gnuplot is not installed");
}

TEST_F(FakeGnuplot, AReadOnlyFolderNamesTheReason) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  install("exit 0\n");
  std::filesystem::permissions(dir_.path(), std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  EXPECT_THROW_WITH(render_png(dir_.file("f.png"), "plot x\n", 200, 150), InputError, "Permission denied");
  std::filesystem::permissions(dir_.path(), std::filesystem::perms::owner_all);
}

}  // namespace
}  // namespace stablebc::plot
