// Figures reach paths a user may type, quotes included.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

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

}  // namespace
}  // namespace stablebc::plot
