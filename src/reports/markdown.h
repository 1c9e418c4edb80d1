#pragma once
/// \file
/// The reports' one writer of markdown tables and one formatter of their
/// numbers, so that every table and every "mean +- SEM" reads alike.
#include <string>
#include <vector>

namespace stablebc::experiments {

/// A pipe table: the header, the |---| rule, then the rows. A pipe inside a
/// cell is escaped (it would split the cell).
class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<std::string> header);
  /// Appends a row; std::logic_error unless it has the header's number of cells.
  MarkdownTable& row(std::vector<std::string> cells);
  bool empty() const { return rows_.empty(); }
  /// "| a | b |\n|---|---|\n| 1 | 2 |\n".
  std::string str() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// "12.34 +- 0.56": the mean and its SEM to `decimals` places.
std::string mean_sem(double mean, double sem, int decimals = 2);
/// "0.0123 +- 0.0045": the mean to 3 significant digits and its SEM to 2, for
/// values whose scale varies (norms, reconstruction errors).
std::string mean_sem_significant(double mean, double sem);

}  // namespace stablebc::experiments
