#include "stablebc/reports/cells.h"

#include <set>

namespace stablebc::experiments {

Cells by_cell(const std::vector<RunRecord>& records) {
  Cells cells;
  for (const auto& r : records)
    for (const auto& [test, m] : r.tests) cells[{r.key.algorithm, r.key.amount, test}][r.key.rep] = m.mean;
  return cells;
}

std::vector<double> cell_values(const Cells& cells, const std::string& algorithm, int64_t demos, int test) {
  std::vector<double> v;
  const auto it = cells.find({algorithm, demos, test});
  if (it != cells.end())
    for (const auto& [rep, x] : it->second) v.push_back(x);
  return v;
}

std::optional<PairedComparison> compare_paired(const Cells& cells, const std::string& algorithm,
                                               const std::string& baseline, int64_t demos, int test) {
  const auto ia = cells.find({algorithm, demos, test}), ib = cells.find({baseline, demos, test});
  if (ia == cells.end() || ib == cells.end()) return std::nullopt;
  PairedComparison c;
  for (const auto& [rep, x] : ia->second)
    if (ib->second.count(rep)) c.a.push_back(x), c.b.push_back(ib->second.at(rep));
  if (c.a.size() < 2) return std::nullopt;
  c.test = stats::paired_t_test(c.a, c.b);
  return c;
}

std::optional<Anova> anova_over_amounts(const Cells& cells, const std::vector<std::string>& algorithms,
                                        const std::vector<int64_t>& amounts, int test) {
  if (algorithms.size() < 2 || amounts.empty()) return std::nullopt;
  std::set<int64_t> reps;
  bool first = true;
  for (const auto& a : algorithms)
    for (int64_t d : amounts) {
      std::set<int64_t> here, both;
      const auto it = cells.find({a, d, test});
      if (it != cells.end())
        for (const auto& [rep, v] : it->second) here.insert(rep);
      if (first) reps = here, first = false;
      for (int64_t r : reps)
        if (here.count(r)) both.insert(r);
      reps = both;
    }
  if (reps.size() < 2) return std::nullopt;
  std::vector<std::vector<std::vector<double>>> y;
  std::vector<double> means(algorithms.size(), 0.0);
  for (int64_t r : reps) {
    std::vector<std::vector<double>> subject;
    for (size_t i = 0; i < algorithms.size(); ++i) {
      std::vector<double> row;
      for (int64_t d : amounts) row.push_back(cells.at({algorithms[i], d, test}).at(r));
      for (double v : row) means[i] += v / static_cast<double>(reps.size() * amounts.size());
      subject.push_back(row);
    }
    y.push_back(subject);
  }
  return Anova{stats::rm_anova_two_way(y), reps.size(), means};
}

}  // namespace stablebc::experiments
