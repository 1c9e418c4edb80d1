#include "stablebc/sources/hdf5_layouts.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "stablebc/common/error.h"

namespace stablebc::sources {
namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The number in "demo_12" / "episode_12"; -1 if the name is not prefix + digits.
int64_t numbered(const std::string& name, const std::string& prefix) {
  if (!starts_with(name, prefix) || name.size() == prefix.size() || name.size() > prefix.size() + 15) return -1;
  int64_t v = 0;
  for (size_t i = prefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    v = v * 10 + (name[i] - '0');
  }
  return v;
}

// Groups named prefix<N>, in the order of N (as robomimic and Minari sort them).
std::vector<std::string> numbered_groups(const H5File& f, const std::string& parent, const std::string& prefix) {
  std::vector<std::pair<int64_t, std::string>> found;
  for (const auto& m : f.members(parent)) {
    const int64_t n = numbered(m, prefix);
    if (n >= 0) found.emplace_back(n, m);
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& [n, name] : found) out.push_back(std::move(name));
  return out;
}

// One demonstration: its group ("" for D4RL's flat file) and, for D4RL, its rows.
struct Episode {
  std::string name;
  std::string group;
  int64_t row0 = 0;
  int64_t rows = -1;  ///< -1: the demonstration's datasets say
};

std::string in_group(const std::string& group, const std::string& key) {
  return group.empty() ? key : group + "/" + key;
}

// The columns a key takes from its dataset, checked against its shape.
std::pair<int64_t, int64_t> columns(const H5File& f, const std::string& path, const KeyRange& key,
                                    const H5Shape& s) {
  const std::string where = f.name() + ": " + path;
  if (s.kind != H5Kind::kFloat)
    throw InputError(fmt::format("{} holds {} values; a state or action must be floating point (float32 or "
                                 "float64)", where, to_string(s.kind)));
  if (s.dims.empty() || s.dims.size() > 2)
    throw InputError(fmt::format("{} has shape [{}]; a state or action is [rows] or [rows, columns]", where,
                                 fmt::join(s.dims, ", ")));
  const int64_t n = s.dims.size() == 2 ? s.dims[1] : 1;
  const int64_t end = key.end < 0 ? n : key.end;
  if (key.begin >= n || end > n || key.begin >= end)
    throw InputError(fmt::format("{}: columns [{}:{}] of a dataset of {} columns", where, key.begin, end, n));
  return {key.begin, end - key.begin};
}

class LayoutReader {
 public:
  LayoutReader(const H5File& f, Format layout, const DataSource& source, bool require_actions)
      : f_(f), layout_(layout), source_(source), require_actions_(require_actions) {}

  Hdf5Read read() {
    Hdf5Read out;
    auto episodes = list_episodes(out);
    out.demos_in_file = static_cast<int64_t>(episodes.size());
    if (episodes.empty()) throw InputError(f_.name() + ": the file holds zero demonstrations");
    if (source_.demos > 0) {
      if (source_.demos > static_cast<int64_t>(episodes.size()))
        throw InputError(fmt::format("{}: {} demonstrations requested, the file has {}{}", f_.name(), source_.demos,
                                     episodes.size(), source_.filter.empty() ? "" : " in mask/" + source_.filter));
      episodes.resize(static_cast<size_t>(source_.demos));
    }
    choose_keys(episodes.front(), out);
    // D4RL's episodes are consecutive rows of one table: read in one block each key.
    std::vector<Episode> blocks = episodes;
    if (layout_ == Format::kD4rl) {
      const auto& last = episodes.back();
      blocks = {{"", "", 0, last.row0 + last.rows}};
    }
    const auto tensors = read_rows(blocks, episodes, out);
    std::vector<int64_t> episode, t;
    for (size_t e = 0; e < episodes.size(); ++e) {
      out.demos.push_back(episodes[e].name);
      for (int64_t r = 0; r < episode_length_[e]; ++r) {
        episode.push_back(static_cast<int64_t>(e));
        t.push_back(r);
      }
    }
    out.data = datasets::make_dataset(tensors[0], tensors[1], tensors[2], std::move(episode), std::move(t));
    return out;
  }

 private:
  std::vector<Episode> list_episodes(Hdf5Read& out) {
    std::vector<Episode> episodes;
    if (layout_ != Format::kRobomimic && !source_.filter.empty())
      throw UsageError("--filter is for robomimic files (their mask/<filter> lists), not " + to_string(layout_));
    if (layout_ == Format::kRobomimic) {
      if (!f_.is_group("data"))
        throw InputError(fmt::format("{}: no group data (a robomimic file has data/demo_N; the root has {})",
                                     f_.name(), f_.listing("/")));
      if (f_.has_attribute("data", "env_args")) out.env_args = f_.string_attribute("data", "env_args");
      std::vector<std::string> names;
      if (!source_.filter.empty()) {
        const std::string mask = "mask/" + source_.filter;
        if (!f_.is_dataset(mask))
          throw InputError(fmt::format("{}: no filter {} (mask has {})", f_.name(), mask, f_.listing("mask")));
        names = f_.read_strings(mask);
        std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
          return std::make_pair(numbered(a, "demo_"), a) < std::make_pair(numbered(b, "demo_"), b);
        });
        for (const auto& n : names)
          if (!f_.is_group("data/" + n))
            throw InputError(fmt::format("{}: {} lists {}, which is not a group under data", f_.name(), mask, n));
      } else {
        names = numbered_groups(f_, "data", "demo_");
      }
      for (const auto& n : names) episodes.push_back({n, "data/" + n});
    } else if (layout_ == Format::kMinari) {
      for (const auto& n : numbered_groups(f_, "/", "episode_")) episodes.push_back({n, n});
    } else {
      episodes = d4rl_episodes();
    }
    return episodes;
  }

  // D4RL: one flat table; an episode ends at a terminal or a timeout.
  std::vector<Episode> d4rl_episodes() {
    const bool terminals = f_.exists("terminals"), timeouts = f_.exists("timeouts");
    if (!terminals && !timeouts)
      throw InputError(fmt::format("{}: no terminals or timeouts, so no episode boundaries (the root has {})",
                                   f_.name(), f_.listing("/")));
    std::vector<int64_t> end;
    for (const char* name : {"terminals", "timeouts"}) {
      if (!f_.exists(name)) continue;
      const auto flags = f_.read_integers(name);
      if (end.empty()) end.assign(flags.size(), 0);
      if (flags.size() != end.size())
        throw InputError(fmt::format("{}: terminals has {} rows but timeouts has {}", f_.name(), end.size(),
                                     flags.size()));
      for (size_t i = 0; i < flags.size(); ++i) end[i] |= flags[i] != 0;
    }
    d4rl_rows_ = static_cast<int64_t>(end.size());
    std::vector<Episode> episodes;
    int64_t start = 0;
    for (int64_t i = 0; i < d4rl_rows_; ++i) {
      if (end[static_cast<size_t>(i)] || i + 1 == d4rl_rows_) {  // the rows after the last end: an episode cut short
        episodes.push_back({fmt::format("episode_{}", episodes.size()), "", start, i + 1 - start});
        start = i + 1;
      }
    }
    return episodes;
  }

  // The keys given, or the layout's defaults (and a file written by save_robomimic names its own).
  void choose_keys(const Episode& first, Hdf5Read& out) {
    out.x = parse_keys(source_.x);
    out.y = parse_keys(source_.y);
    out.u = parse_keys(source_.u);
    bool default_u = source_.u.empty();
    if (layout_ == Format::kRobomimic && f_.has_attribute("data", "stablebc_keys")) {
      const std::string keys = f_.string_attribute("data", "stablebc_keys");  // "x;y;u"
      const auto a = keys.find(';'), b = keys.rfind(';');
      if (a == std::string::npos || a == b) throw InputError(f_.name() + ": data's attribute stablebc_keys is malformed");
      if (source_.x.empty()) out.x = parse_keys(keys.substr(0, a));
      if (source_.x.empty() && source_.y.empty()) out.y = parse_keys(keys.substr(a + 1, b - a - 1));
      if (source_.u.empty()) out.u = parse_keys(keys.substr(b + 1));
    }
    if (out.x.empty()) {
      if (layout_ == Format::kRobomimic) {
        throw UsageError(fmt::format("{}: a robomimic file needs --x, the keys of the robot state (e.g. --x "
                                     "obs/robot0_joint_pos); {}/obs has {}",
                                     f_.name(), first.group, f_.listing(first.group + "/obs")));
      }
      out.x = parse_keys("observations");
    }
    if (out.u.empty()) out.u = parse_keys("actions");
    const std::string first_u = in_group(first.group, out.u.front().path);
    if (default_u && !require_actions_ && !f_.exists(first_u)) out.u.clear();
    for (const auto* part : {&out.x, &out.y, &out.u})
      for (const auto& k : *part) {
        const std::string p = in_group(first.group, k.path);
        if (f_.is_group(p))
          throw InputError(fmt::format("{}: {} is a group, not a dataset: choose keys in it (it has {})", f_.name(),
                                       p, f_.listing(p)));
      }
  }

  // How many rows a demonstration has, and whether a key may have one more
  // (Minari's observations: the last one comes after the final action).
  int64_t episode_rows(const Episode& e, const Hdf5Read& keys) {
    if (e.rows >= 0) return e.rows;
    const KeyRange& ref = keys.u.empty() ? keys.x.front() : keys.u.front();
    const std::string path = in_group(e.group, ref.path);
    const auto s = f_.shape(path);
    if (s.dims.empty()) throw InputError(fmt::format("{}: {} is a scalar, not rows", f_.name(), path));
    int64_t n = s.dims[0];
    if (layout_ == Format::kMinari && keys.u.empty()) n -= 1;  // only observations: N + 1 of them
    if (n <= 0) throw InputError(fmt::format("{}: {} has zero steps ({} has 0 rows)", f_.name(), e.group, path));
    return n;
  }

  // Where a row of the blocks read lies: its demonstration and step.
  std::pair<std::string, int64_t> locate(const std::vector<Episode>& episodes, size_t block, int64_t r) const {
    if (layout_ != Format::kD4rl) return {episodes[block].name, r};
    int64_t start = 0;
    for (size_t e = 0; e < episodes.size(); ++e) {
      if (r < start + episode_length_[e]) return {episodes[e].name, r - start};
      start += episode_length_[e];
    }
    return {"?", r};
  }

  std::array<torch::Tensor, 3> read_rows(const std::vector<Episode>& blocks, const std::vector<Episode>& episodes,
                                         Hdf5Read& out) {
    for (const auto& e : episodes) episode_length_.push_back(e.rows);
    struct Plan {
      std::string path;
      int64_t col0, cols;
    };
    // Shapes first: every key of every demonstration, before anything is read.
    std::vector<int64_t> rows(blocks.size());
    std::vector<std::vector<Plan>> plans[3];
    int64_t widths[3] = {0, 0, 0};
    double total = 0;
    int64_t total_rows = 0;
    const std::vector<KeyRange>* parts[3] = {&out.x, &out.y, &out.u};
    const char* names[3] = {"x", "y", "u"};
    for (size_t e = 0; e < blocks.size(); ++e) {
      const auto& ep = blocks[e];
      rows[e] = episode_rows(ep, out);
      if (layout_ != Format::kD4rl) episode_length_[e] = rows[e];
      total_rows += rows[e];
      for (int p = 0; p < 3; ++p) {
        plans[p].emplace_back();
        int64_t width = 0;
        for (const auto& k : *parts[p]) {
          const std::string path = in_group(ep.group, k.path);
          const auto s = f_.shape(path);
          const auto [col0, cols] = columns(f_, path, k, s);
          const int64_t have = s.dims[0];
          const bool one_more = layout_ == Format::kMinari && have == rows[e] + 1;
          if (ep.rows >= 0 ? have != d4rl_rows_ : have != rows[e] && !one_more) {
            const KeyRange& ref = out.u.empty() ? out.x.front() : out.u.front();
            throw InputError(fmt::format("{}: {} has {} rows but {} has {}", f_.name(), path, have,
                                         in_group(ep.group, ref.path), ep.rows >= 0 ? d4rl_rows_ : rows[e]));
          }
          plans[p].back().push_back({path, col0, cols});
          width += cols;
        }
        if (e == 0) widths[p] = width;
        if (e > 0 && width != widths[p])
          throw InputError(fmt::format("{}: {} ({}) has {} columns in {} but {} in {}", f_.name(), keys_text(*parts[p]),
                                       names[p], width, ep.group, widths[p], blocks[0].group));
        total += static_cast<double>(rows[e]) * static_cast<double>(width) * 8.0;
      }
    }
    for (size_t e = 0; e < blocks.size(); ++e) {
      const auto& g = blocks[e].group;
      if (layout_ != Format::kRobomimic || !f_.has_attribute(g, "num_samples")) continue;
      const int64_t declared = f_.integer_attribute(g, "num_samples");
      if (declared != rows[e])
        throw InputError(fmt::format("{}: {} declares num_samples {} but has {} rows", f_.name(), g, declared,
                                     rows[e]));
    }
    check_memory(total, f_.name());  // the tensors, read into directly
    std::array<torch::Tensor, 3> tensors;
    for (int p = 0; p < 3; ++p) {
      tensors[p] = torch::empty({total_rows, widths[p]}, torch::kFloat64);
      double* dst = tensors[p].data_ptr<double>();
      int64_t row = 0;
      for (size_t e = 0; e < blocks.size(); ++e) {
        int64_t col = 0;
        for (const auto& plan : plans[p][e]) {
          // Straight into the tensor's columns (HDF5 converts float32 as it reads), then checked.
          double* at = dst + row * widths[p];
          f_.read_doubles_into(plan.path, blocks[e].row0, rows[e], plan.col0, plan.cols, at, widths[p], col);
          for (int64_t r = 0; r < rows[e]; ++r)
            for (int64_t c = 0; c < plan.cols; ++c) {
              const double v = at[r * widths[p] + col + c];
              if (!std::isfinite(v)) {
                const auto [demo, step] = locate(episodes, e, r);
                throw InputError(fmt::format("{}: {} ({}) row {}, column {} is {} (demonstration {}, step {})",
                                             f_.name(), plan.path, names[p], blocks[e].row0 + r, plan.col0 + c, v,
                                             demo, step));
              }
            }
          col += plan.cols;
        }
        row += rows[e];
      }
    }
    return tensors;
  }

  const H5File& f_;
  Format layout_;
  const DataSource& source_;
  bool require_actions_;
  int64_t d4rl_rows_ = 0;
  std::vector<int64_t> episode_length_;  ///< rows of each demonstration taken
};

}  // namespace

Format detect_layout(const H5File& f) {
  if (f.is_group("data")) return Format::kRobomimic;
  if (f.is_dataset("observations") || f.is_dataset("actions")) return Format::kD4rl;
  for (const auto& m : f.members("/"))
    if (numbered(m, "episode_") >= 0 && f.is_group(m)) return Format::kMinari;
  throw InputError(fmt::format("{}: neither robomimic (data/demo_N), D4RL (observations, actions at the root) nor "
                               "Minari (episode_K groups); the root has {}",
                               f.name(), f.listing("/")));
}

Hdf5Read read_layout(const H5File& file, Format layout, const DataSource& source, bool require_actions) {
  return LayoutReader(file, layout, source, require_actions).read();
}

}  // namespace stablebc::sources
