// The documentation stays true where a test can tell: the README is a page
// that points, every relative link resolves, and the README's verdicts are
// the committed report's.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"

namespace stablebc {
namespace {

namespace fs = std::filesystem;
const std::string kRoot = STABLEBC_SOURCE_DIR;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> out;
  std::string cell;
  for (size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return out;
}

TEST(Docs, TheReadmePointsInsteadOfCopying) {
  const auto readme = lines_of(read_text_file(kRoot + "/README.md"));
  EXPECT_LE(readme.size(), 250u);
}

TEST(Docs, EveryRelativeLinkResolves) {
  std::vector<fs::path> pages = {kRoot + "/README.md", kRoot + "/CHANGELOG.md"};
  for (const auto& e : fs::directory_iterator(kRoot + "/docs"))
    if (e.path().extension() == ".md") pages.push_back(e.path());
  const std::regex link(R"(\]\(([^)#\s]+)(#[^)]*)?\))");
  size_t checked = 0;
  for (const auto& page : pages) {
    const std::string text = read_text_file(page.string());
    for (std::sregex_iterator it(text.begin(), text.end(), link), end; it != end; ++it) {
      const std::string target = (*it)[1];
      if (target.rfind("http", 0) == 0) continue;
      EXPECT_TRUE(fs::exists(page.parent_path() / target)) << page << " links to a missing " << target;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20u);
}

TEST(Docs, TheReadmesVerdictsAreTheReports) {
  // report.md's claims table: task | claim | the paper reports | measured here | verdict
  std::map<std::pair<std::string, std::string>, std::string> report;
  bool in_claims = false;
  for (const auto& line : lines_of(read_text_file(kRoot + "/results/paper/report.md"))) {
    if (line.rfind("## ", 0) == 0) in_claims = line == "## Claims";
    if (!in_claims || line.rfind("| ", 0) != 0) continue;
    const auto c = cells_of(line);
    // The claims of tasks not in this folder (the arm's) are listed as not run.
    if (c.size() == 5 && c[0] != "task" && c[4] != "not run") report[{c[0], c[1]}] = c[4];
  }
  size_t rows = 0;
  for (const auto& line : lines_of(read_text_file(kRoot + "/README.md"))) {
    if (line.rfind("| ", 0) != 0) continue;
    const auto c = cells_of(line);
    if (c.size() != 3 || c[0] == "task" || c[0] == "page") continue;
    const auto it = report.find({c[0], c[1]});
    if (it == report.end() && c[0].find('/') != std::string::npos) continue;  // the documentation table
    ASSERT_NE(it, report.end()) << "README claim not in the report: " << c[0] << ": " << c[1];
    const std::string& full = it->second;  // e.g. "holds in part (21 of 24)", "does not hold; the opposite ..."
    const bool same = full == c[2] || full.rfind(c[2] + " (", 0) == 0 || full.rfind(c[2] + ";", 0) == 0;
    EXPECT_TRUE(same) << c[1] << ": README says '" << c[2] << "', the report '" << full << "'";
    ++rows;
  }
  EXPECT_EQ(rows, report.size());  // every claim of the report, once
  EXPECT_EQ(rows, 16u);
}

TEST(Docs, ExtendingNamesFilesThatExist) {
  // Every concrete path docs/extending.md tells a contributor to touch is there.
  const std::string text = read_text_file(kRoot + "/docs/extending.md");
  const std::regex path("`((src|tests|models|datasets|examples|train|eval)/[A-Za-z0-9_./]+)`");
  size_t checked = 0;
  for (std::sregex_iterator it(text.begin(), text.end(), path), end; it != end; ++it) {
    const std::string p = (*it)[1];
    EXPECT_TRUE(fs::exists(kRoot + "/" + p)) << "docs/extending.md names a missing " << p;
    ++checked;
  }
  EXPECT_GT(checked, 10u);
}

TEST(Docs, NoLayerComparesAnAlgorithmsName) {
  // docs/extending.md: the layers ask the registry (src/algorithms) and never
  // branch on an algorithm's name. "bc" and "stable_bc" are also the names of
  // the two losses, which their own parsers read.
  const std::map<std::string, std::string> loss_parsers = {{"src/training/train_run.cpp", ""},
                                                           {"src/loss/stable_bc_loss.cpp", ""}};
  std::vector<std::string> names;
  for (const auto& a : algorithms::all_algorithms()) names.push_back(a.name);
  for (const char* dir : {"src", "train", "eval", "models", "datasets"}) {
    for (const auto& e : fs::recursive_directory_iterator(kRoot + "/" + dir)) {
      const auto ext = e.path().extension();
      if (ext != ".cpp" && ext != ".h") continue;
      const std::string rel = fs::relative(e.path(), kRoot).string();
      if (rel.rfind("src/algorithms/", 0) == 0) continue;
      const std::string text = read_text_file(e.path().string());
      for (const auto& n : names) {
        if (loss_parsers.count(rel) && (n == "bc" || n == "stable_bc")) continue;
        const std::regex compared("(==|!=)\\s*\"" + n + "\"|\"" + n + "\"\\s*(==|!=)|find\\([^;]*\"" + n + "\"\\)");
        EXPECT_FALSE(std::regex_search(text, compared)) << rel << " compares an algorithm's name: " << n;
      }
    }
  }
}

TEST(Docs, NoLayerIncludesOneAboveIt) {
  // docs/layout.md: core < tasks < runner < reports < studies; a header of a
  // layer includes only its own layer's and those below.
  const std::vector<std::vector<std::string>> layers = {
      {"common", "runtime", "datasets", "sources", "onnx", "dynamics", "loss", "models", "training"},
      {"envs", "experts", "vision", "augment", "algorithms", "tasks", "stats", "plot"},
      {"runner"},
      {"reports"},
      {"studies"}};
  std::map<std::string, size_t> level;
  for (size_t i = 0; i < layers.size(); ++i)
    for (const auto& area : layers[i]) level[area] = i;
  const std::regex include("#include \"stablebc/([a-z_]+)/");
  size_t checked = 0;
  for (const char* dir : {"src", "models", "datasets"}) {
    for (const auto& e : fs::recursive_directory_iterator(kRoot + "/" + dir)) {
      const auto ext = e.path().extension();
      if (ext != ".cpp" && ext != ".h") continue;
      const std::string area = e.path().parent_path().filename().string();
      if (!level.count(area)) continue;  // src/cli: the command line, above every layer
      const std::string text = read_text_file(e.path().string());
      for (std::sregex_iterator it(text.begin(), text.end(), include), end; it != end; ++it) {
        const std::string used = (*it)[1];
        ASSERT_TRUE(level.count(used)) << e.path() << " includes an unknown area " << used;
        EXPECT_LE(level[used], level[area]) << fs::relative(e.path(), kRoot) << " (" << area
                                            << ") includes stablebc/" << used << ", a layer above it";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200u);
}

}  // namespace
}  // namespace stablebc
