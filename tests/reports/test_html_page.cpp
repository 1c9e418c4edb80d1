// The report page: the project's markdown subset as one self-contained HTML file.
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
  EXPECT_NE(page.find("<tr><th>a</th><th>verdict</th></tr>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"holds\">holds</td>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"fails\">does not hold</td>"), std::string::npos);
  EXPECT_EQ(page.find("---"), std::string::npos);
  EXPECT_NE(page.find("<p>some <strong>bold</strong> text</p>"), std::string::npos);
  EXPECT_NE(page.find("src=\"data:image/png;base64,Zm9vYmFy\""), std::string::npos);
  EXPECT_THROW_WITH(html_page("t", "![x](missing.png)\n", dir.path()), InputError, "missing.png");
  // Only a verdict column is coloured; repeated headings get distinct ids; a bare '#' is text.
  const auto plain = html_page("t", "| note |\n|---|\n| holds |\n\n## A\n\n## A\n\n#\n", dir.path());
  EXPECT_NE(plain.find("<td>holds</td>"), std::string::npos);
  EXPECT_NE(plain.find("<h2 id=\"a-2\">A</h2>"), std::string::npos);
  EXPECT_NE(plain.find("<p>#</p>"), std::string::npos);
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
