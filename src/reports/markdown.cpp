#include "stablebc/reports/markdown.h"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

namespace stablebc::experiments {
namespace {

std::string line(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const auto& c : cells) {
    std::string cell;
    for (char ch : c) cell += ch == '|' ? std::string("\\|") : std::string(1, ch);
    s += " " + cell + " |";
  }
  return s + "\n";
}

}  // namespace

MarkdownTable::MarkdownTable(std::vector<std::string> header) : header_(std::move(header)) {}

MarkdownTable& MarkdownTable::row(std::vector<std::string> cells) {
  if (cells.size() != header_.size())
    throw std::logic_error(fmt::format("markdown table: a row of {} cells under a header of {}", cells.size(),
                                       header_.size()));
  rows_.push_back(std::move(cells));
  return *this;
}

std::string MarkdownTable::str() const {
  std::string s = line(header_) + "|";
  for (size_t i = 0; i < header_.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& r : rows_) s += line(r);
  return s;
}

std::string mean_sem(double mean, double sem, int decimals) {
  return fmt::format("{:.{}f} +- {:.{}f}", mean, decimals, sem, decimals);
}

std::string mean_sem_significant(double mean, double sem) { return fmt::format("{:.3g} +- {:.2g}", mean, sem); }

}  // namespace stablebc::experiments
