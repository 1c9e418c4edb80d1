// The report page: markdown rendered by cmark-gfm as one self-contained HTML file.
#include <gtest/gtest.h>

#include "stablebc/common/error.h"
#include "stablebc/reports/html_page.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;

TEST(HtmlPage, RendersTablesListsAndEscapes) {
  TempDir dir;
  stablebc::testing::write_file(dir.file("a.png"), "foobar");
  const auto page = html_page("T <1>", "# Title\n\n- one `x<y`\n- two\n\n| a | verdict |\n|---|---|\n| 1 | holds |\n"
                                       "| 2 | does not hold |\n\nsome **bold** text\n\n![fig](a.png)\n",
                              dir.path());
  EXPECT_NE(page.find("<title>T &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(page.find("<h1 id=\"title\">Title</h1>"), std::string::npos);
  EXPECT_NE(page.find("<li>one <code>x&lt;y</code></li>"), std::string::npos);
  EXPECT_NE(page.find("<th>a</th>\n<th>verdict</th>"), std::string::npos);
  EXPECT_NE(page.find("<td>1</td>\n<td class=\"holds\">holds</td>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"fails\">does not hold</td>"), std::string::npos);
  EXPECT_EQ(page.find("---"), std::string::npos);
  EXPECT_NE(page.find("<p>some <strong>bold</strong> text</p>"), std::string::npos);
  EXPECT_NE(page.find("src=\"data:image/png;base64,Zm9vYmFy\""), std::string::npos);
  EXPECT_NE(page.find("alt=\"fig\""), std::string::npos);
  EXPECT_THROW_WITH(html_page("t", "![x](missing.png)\n", dir.path()), InputError, "missing.png");
  EXPECT_THROW_WITH(html_page("t", "![x](a.svg)\n", dir.path()), InputError, "a.svg: a report image must be");
}

TEST(HtmlPage, ColoursOnlyVerdictsAndNumbersRepeatedHeadings) {
  TempDir dir;
  const auto page =
      html_page("t", "| note | verdict |\n|---|:---:|\n| holds | not run |\n\n## A\n\n## A `b`\n\n## A\n\n#5\n", dir.path());
  EXPECT_NE(page.find("<td>holds</td>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"notrun\" align=\"center\">not run</td>"), std::string::npos);
  EXPECT_NE(page.find("<h2 id=\"a\">A</h2>"), std::string::npos);
  EXPECT_NE(page.find("<h2 id=\"a-b\">A <code>b</code></h2>"), std::string::npos);
  EXPECT_NE(page.find("<h2 id=\"a-2\">A</h2>"), std::string::npos);
  EXPECT_NE(page.find("<p>#5</p>"), std::string::npos);
}

TEST(HtmlPage, PassesNoRawHtmlThrough) {
  TempDir dir;
  const auto page = html_page("t", "a <script>alert(1)</script> b\n\n<div>x</div>\n\n[l](javascript:alert(1))\n", dir.path());
  EXPECT_EQ(page.find("<script>"), std::string::npos);
  EXPECT_EQ(page.find("<div>"), std::string::npos);
  EXPECT_EQ(page.find("javascript:"), std::string::npos);
  EXPECT_NE(page.find("raw HTML omitted"), std::string::npos);
}

TEST(HtmlPage, Base64MatchesTheRfcVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace stablebc::experiments
