#include "stablebc/datasets/csv_format.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/datasets/csv_fields.h"

namespace stablebc::datasets {
namespace {

// Where each kind of column sits in a row.
struct Layout {
  int episode_col = -1;
  int t_col = -1;
  std::vector<int> x_cols, y_cols, u_cols;  // index k -> field position
};

// Fills `cols` so that cols[k] is the field of "<prefix>k"; checks contiguity.
void place_indexed(const std::string& path, int line, const std::map<int, int>& found,
                   char prefix, std::vector<int>& cols) {
  if (found.empty()) return;
  const int max_index = found.rbegin()->first;
  for (int k = 0; k <= max_index; ++k) {
    if (!found.count(k))
      throw_input_error(path, line, 0,
                        fmt::format("column {}{} is missing (found {}{}; indices must run "
                                    "from 0 without gaps)",
                                    prefix, k, prefix, max_index));
  }
  for (const auto& [k, field] : found) cols.push_back(field);
}

Layout parse_header(const std::string& path, int line, const std::vector<std::string>& names) {
  Layout layout;
  std::map<int, int> xs, ys, us;
  for (int c = 0; c < static_cast<int>(names.size()); ++c) {
    const std::string& name = names[c];
    auto duplicate = [&] {
      throw_input_error(path, line, c + 1, "duplicate column '" + shown(name) + "'");
    };
    if (name == "episode") {
      if (layout.episode_col >= 0) duplicate();
      layout.episode_col = c;
      continue;
    }
    if (name == "t") {
      if (layout.t_col >= 0) duplicate();
      layout.t_col = c;
      continue;
    }
    const char kind = name.empty() ? '\0' : name[0];
    const std::string digits = name.size() > 1 ? name.substr(1) : "";
    const bool numeric = !digits.empty() && digits.size() < 7 &&
                         digits.find_first_not_of("0123456789") == std::string::npos &&
                         (digits == "0" || digits[0] != '0');
    std::map<int, int>* target = kind == 'x' ? &xs : kind == 'y' ? &ys : kind == 'u' ? &us : nullptr;
    if (!target || !numeric)
      throw_input_error(path, line, c + 1,
                        "unknown column '" + shown(name) +
                            "' (expected episode, t, x<k>, y<k> or u<k>)");
    const int k = std::stoi(digits);
    if (target->count(k)) duplicate();
    (*target)[k] = c;
  }
  place_indexed(path, line, xs, 'x', layout.x_cols);
  place_indexed(path, line, ys, 'y', layout.y_cols);
  place_indexed(path, line, us, 'u', layout.u_cols);
  if (layout.x_cols.empty()) throw_input_error(path, line, 0, "header has no x columns");
  return layout;
}

// The layout of a user's own header: each named column looked up by name.
Layout map_header(const std::string& path, int line, const std::vector<std::string>& names,
                  const CsvColumns& columns) {
  std::map<std::string, int> where;
  for (int c = 0; c < static_cast<int>(names.size()); ++c) {
    if (where.count(names[c]))
      throw_input_error(path, line, c + 1, "duplicate column '" + shown(names[c]) + "'");
    where[names[c]] = c;
  }
  auto find = [&](const std::string& name) {
    const auto it = where.find(name);
    if (it == where.end()) {
      std::string listed;
      for (size_t c = 0; c < names.size() && c < 12; ++c) listed += (c ? ", " : "") + shown(names[c]);
      if (names.size() > 12) listed += ", ...";
      throw_input_error(path, line, 0,
                        "no column '" + shown(name) + "' in the header (it has: " + listed + ")");
    }
    return it->second;
  };
  Layout layout;
  for (const auto& name : columns.x) layout.x_cols.push_back(find(name));
  for (const auto& name : columns.y) layout.y_cols.push_back(find(name));
  for (const auto& name : columns.u) layout.u_cols.push_back(find(name));
  if (!columns.episode.empty()) layout.episode_col = find(columns.episode);
  if (!columns.t.empty()) layout.t_col = find(columns.t);
  return layout;
}

void check_dimension(const std::string& path, const char* what, size_t have, int64_t want) {
  if (want >= 0 && static_cast<int64_t>(have) != want)
    throw_input_error(path, 0, 0,
                      fmt::format("has {} {} columns, expected {}", have, what, want));
}

// The lines of a file's text, in place: [begin, end) of each, without its '\n'.
class Lines {
 public:
  explicit Lines(const std::string& text) : text_(text) {}
  bool next(size_t& begin, size_t& end) {
    if (pos_ >= text_.size()) return false;
    begin = pos_;
    end = std::min(text_.find('\n', pos_), text_.size());
    pos_ = end + 1;
    return true;
  }

 private:
  const std::string& text_;
  size_t pos_ = 0;
};

// A line with values (the header or a row): anything but blanks, or a
// comment after them. The one rule of the row count and the parse.
bool holds_values(const std::string& text, size_t begin, size_t end) {
  const size_t first = text.find_first_not_of(" \t\r", begin);
  return first < end && text[first] != '#';
}

}  // namespace

CsvLoadOptions states_for_policy(int64_t nx, int64_t ny) {
  CsvLoadOptions o;
  o.expect_nx = nx;
  o.expect_ny = ny;
  o.require_actions = false;
  return o;
}

Dataset load_csv(const std::string& path, const CsvLoadOptions& options) {
  const CsvColumns& named = options.columns;
  if (named.x.empty() && (!named.y.empty() || !named.u.empty() || !named.episode.empty() ||
                          !named.t.empty()))
    throw_input_error(path, 0, 0, "CsvColumns names y, u, episode or t columns but no x column");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw_input_error(path, 0, 0, "is a directory, not a CSV file");
  // Whole file, opened once (read_text_file names a file it cannot open): a
  // UTF-8 byte-order mark is dropped, and old Mac (CR-only) or Windows
  // (CRLF) line ends read as plain line ends.
  std::string content = read_text_file(path);
  if (content.compare(0, 3, "\xEF\xBB\xBF") == 0) content.erase(0, 3);
  if (content.find('\n') == std::string::npos)
    std::replace(content.begin(), content.end(), '\r', '\n');
  // Lines are read out of `content` in place (no second copy of the file)
  // and parsed straight into tensors made for its rows (counted first), so
  // that the peak is the file and its values once (docs/robot-data.md).
  size_t lines_with_values = 0;
  size_t begin = 0, end = 0;
  for (Lines lines(content); lines.next(begin, end);) lines_with_values += holds_values(content, begin, end);

  Layout layout;
  bool have_header = false;
  size_t width = 0;
  // One column block per kind: its tensor and where its values go.
  struct Block {
    const std::vector<int>* cols = nullptr;
    torch::Tensor values;
    double* next = nullptr;
  };
  Block blocks[3];
  size_t data_rows = 0;
  std::vector<int64_t> episode, t;
  std::string raw;
  int line = 0;
  for (Lines lines(content); lines.next(begin, end);) {
    ++line;
    if (!holds_values(content, begin, end)) continue;
    raw.assign(content, begin, end - begin);
    const std::string text = trim(raw);
    const auto fields = split_fields(text);
    if (!have_header) {
      layout = options.columns.x.empty() ? parse_header(path, line, fields)
                                         : map_header(path, line, fields, options.columns);
      width = fields.size();
      have_header = true;
      check_dimension(path, "x", layout.x_cols.size(), options.expect_nx);
      check_dimension(path, "y", layout.y_cols.size(), options.expect_ny);
      if (options.require_actions && layout.u_cols.empty())
        throw_input_error(path, line, 0, "header has no u (action) columns");
      if (options.require_actions || !layout.u_cols.empty())
        check_dimension(path, "u", layout.u_cols.size(), options.expect_nu);
      data_rows = lines_with_values - 1;  // all but the header
      const std::vector<int>* kinds[3] = {&layout.x_cols, &layout.y_cols, &layout.u_cols};
      for (int b = 0; b < 3; ++b) {
        blocks[b].cols = kinds[b];
        blocks[b].values =
            torch::empty({static_cast<int64_t>(data_rows), static_cast<int64_t>(kinds[b]->size())}, torch::kFloat64);
        blocks[b].next = blocks[b].values.data_ptr<double>();
      }
      episode.reserve(data_rows);
      t.reserve(data_rows);
      continue;
    }
    if (fields.size() != width)
      throw_input_error(path, line, 0,
                        fmt::format("expected {} fields as in the header, found {}", width,
                                    fields.size()));
    if (episode.size() == data_rows)  // cannot happen (one rule counts and parses): no write past the tensors
      throw Error(fmt::format("{}:{}: internal error: more data rows than counted", path, line));
    for (auto& b : blocks)
      for (int c : *b.cols) *b.next++ = parse_number(path, line, c + 1, fields[c]);
    const int64_t row = static_cast<int64_t>(episode.size());
    episode.push_back(layout.episode_col >= 0
                          ? parse_integer(path, line, layout.episode_col + 1, fields[layout.episode_col])
                          : row);
    t.push_back(layout.t_col >= 0 ? parse_integer(path, line, layout.t_col + 1, fields[layout.t_col])
                                  : 0);
  }
  if (!have_header) throw_input_error(path, 0, 0, "empty file: no header line");
  const int64_t n = static_cast<int64_t>(episode.size());
  if (n == 0) throw_input_error(path, 0, 0, "empty dataset: header but no data rows");

  content = std::string();  // parsed: its memory goes before the tensors are used
  return make_dataset(blocks[0].values, blocks[1].values, blocks[2].values, std::move(episode), std::move(t));
}

void save_csv(const Dataset& data, const std::string& path) {
  data.validate();
  std::string text = "episode,t";
  for (int64_t k = 0; k < data.nx(); ++k) text += fmt::format(",x{}", k);
  for (int64_t k = 0; k < data.ny(); ++k) text += fmt::format(",y{}", k);
  for (int64_t k = 0; k < data.nu(); ++k) text += fmt::format(",u{}", k);
  text += '\n';
  auto x = data.x.contiguous(), y = data.y.contiguous(), u = data.u.contiguous();
  const double* xp = x.data_ptr<double>();
  const double* yp = y.data_ptr<double>();
  const double* up = u.data_ptr<double>();
  for (int64_t i = 0; i < data.size(); ++i) {
    text += fmt::format("{},{}", data.episode[i], data.t[i]);
    for (int64_t k = 0; k < data.nx(); ++k) text += fmt::format(",{:.17g}", xp[i * data.nx() + k]);
    for (int64_t k = 0; k < data.ny(); ++k) text += fmt::format(",{:.17g}", yp[i * data.ny() + k]);
    for (int64_t k = 0; k < data.nu(); ++k) text += fmt::format(",{:.17g}", up[i * data.nu() + k]);
    text += '\n';
  }
  write_text_atomically(path, text);
}

}  // namespace stablebc::datasets
