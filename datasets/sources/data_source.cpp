#include "stablebc/sources/data_source.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/sources/hdf5_file.h"
#include "stablebc/sources/hdf5_layouts.h"

namespace stablebc::sources {
namespace {

using Json = nlohmann::ordered_json;

const std::vector<std::pair<Format, std::string>>& format_table() {
  static const std::vector<std::pair<Format, std::string>> table = {
      {Format::kAuto, "auto"},         {Format::kCsv, "csv"},   {Format::kRowsJson, "rows-json"},
      {Format::kRobomimic, "robomimic"}, {Format::kD4rl, "d4rl"}, {Format::kMinari, "minari"}};
  return table;
}

bool is_hdf5_layout(Format f) { return f == Format::kRobomimic || f == Format::kD4rl || f == Format::kMinari; }

std::string extension(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(dot);
}

int64_t parse_column(const std::string& text, const std::string& key) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
    throw UsageError(fmt::format("key '{}': '{}' is not a column number", key, text));
  return std::stoll(text);
}

std::vector<std::string> key_texts(const std::vector<KeyRange>& keys) {
  std::vector<std::string> out;
  for (const auto& k : keys) out.push_back(k.text());
  return out;
}

// A task's dimensions, checked for every layout as the CSV loader checks its columns.
void check_dimensions(const datasets::Dataset& d, const datasets::CsvLoadOptions& want, const std::string& file,
                      const Hdf5Read* keys) {
  const std::pair<const char*, std::pair<int64_t, int64_t>> dims[] = {
      {"x", {d.nx(), want.expect_nx}}, {"y", {d.ny(), want.expect_ny}}, {"u", {d.nu(), want.expect_nu}}};
  for (const auto& [part, have_want] : dims) {
    const auto [have, expected] = have_want;
    if (expected < 0 || have == expected) continue;
    if (std::string(part) == "u" && have == 0 && !want.require_actions) continue;
    std::string from;
    if (keys) {
      const auto& k = part[0] == 'x' ? keys->x : part[0] == 'y' ? keys->y : keys->u;
      from = k.empty() ? " (no keys)" : " (from " + keys_text(k) + ")";
    }
    throw InputError(fmt::format("{}: {} has {} columns{}, expected {}", file, part, have, from, expected));
  }
}

LoadedData load_hdf5(const DataSource& source, Format layout, const datasets::CsvLoadOptions& csv) {
  const auto file = H5File::open(source.path);
  if (layout == Format::kAuto) layout = detect_layout(file);
  auto read = read_layout(file, layout, source, csv.require_actions);
  if (csv.require_actions && read.data.nu() == 0)
    throw InputError(source.path + ": no action columns (give --u KEY)");
  check_dimensions(read.data, csv, source.path, &read);
  LoadedData out;
  out.format = layout;
  Json origin = Json::object();
  origin["file"] = source.path;
  origin["format"] = to_string(layout);
  origin["x"] = key_texts(read.x);
  origin["y"] = key_texts(read.y);
  origin["u"] = key_texts(read.u);
  if (!source.filter.empty()) origin["filter"] = source.filter;
  origin["demos"] = read.demos.size();
  origin["demos_in_file"] = read.demos_in_file;
  if (layout != Format::kD4rl) origin["demo_names"] = read.demos;
  if (!read.env_args.empty()) {
    const auto env = Json::parse(read.env_args, nullptr, /*allow_exceptions=*/false);
    origin["env_args"] = env.is_discarded() ? Json(read.env_args) : env;
  }
  // A file's names and env_args need not be UTF-8: invalid bytes become U+FFFD
  // instead of a JSON exception (found by fuzzing).
  out.origin_json = origin.dump(-1, ' ', false, Json::error_handler_t::replace);
  out.data = std::move(read.data);
  return out;
}

}  // namespace

Format parse_format(const std::string& name) {
  for (const auto& [f, n] : format_table())
    if (n == name) return f;
  throw UsageError(fmt::format("unknown data format '{}' (expected {})", name, fmt::join(format_names(), ", ")));
}

std::string to_string(Format format) {
  for (const auto& [f, n] : format_table())
    if (f == format) return n;
  return "?";
}

std::vector<std::string> format_names() {
  std::vector<std::string> out;
  for (const auto& [f, n] : format_table()) out.push_back(n);
  return out;
}

std::string KeyRange::text() const {
  if (begin == 0 && end < 0) return path;
  return fmt::format("{}[{}:{}]", path, begin, end < 0 ? "" : std::to_string(end));
}

std::vector<KeyRange> parse_keys(const std::string& text) {
  std::vector<KeyRange> out;
  if (text.empty()) return out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw UsageError(fmt::format("keys '{}': an empty key", text));
    KeyRange k;
    const auto open = item.find('[');
    k.path = item.substr(0, open);
    if (k.path.empty() || k.path.find_first_of(" \t]") != std::string::npos)
      throw UsageError(fmt::format("key '{}' is not a dataset path", item));
    if (open != std::string::npos) {
      const auto colon = item.find(':', open);
      if (item.back() != ']' || colon == std::string::npos)
        throw UsageError(fmt::format("key '{}': a column range is [begin:end], e.g. observations[0:7]", item));
      const std::string b = item.substr(open + 1, colon - open - 1);
      const std::string e = item.substr(colon + 1, item.size() - colon - 2);
      k.begin = b.empty() ? 0 : parse_column(b, item);
      k.end = e.empty() ? -1 : parse_column(e, item);
      if (k.end >= 0 && k.end <= k.begin) throw UsageError(fmt::format("key '{}': an empty column range", item));
    }
    out.push_back(std::move(k));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string keys_text(const std::vector<KeyRange>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ",") + k.text();
  return out;
}

bool is_hdf5_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  return in.read(head, 8) && std::memcmp(head, "\x89HDF\r\n\x1a\n", 8) == 0;
}

bool reads_as_hdf5(const DataSource& source) {
  if (is_hdf5_layout(source.format)) return true;
  if (source.format != Format::kAuto) return false;
  // By name too: a damaged file gets HDF5's message.
  const std::string ext = extension(source.path);
  return ext == ".h5" || ext == ".hdf5" || ext == ".hdf" || ext == ".he5" || is_hdf5_file(source.path);
}

LoadedData load_data(const DataSource& source, const datasets::CsvLoadOptions& csv) {
  if (reads_as_hdf5(source)) return load_hdf5(source, source.format, csv);
  Format format = source.format;
  const bool keys_given = !source.x.empty() || !source.y.empty() || !source.u.empty() || !source.filter.empty();
  if (format == Format::kAuto) format = extension(source.path) == ".json" ? Format::kRowsJson : Format::kCsv;
  if (keys_given)
    throw UsageError(fmt::format("{}: --x, --y, --u and --filter are for HDF5 files; this is read as {}", source.path,
                                 to_string(format)));
  LoadedData out;
  out.format = format;
  if (format == Format::kRowsJson) {
    auto layout = source.rows_json;
    if (layout.nx <= 0 && csv.expect_nx > 0 && csv.expect_nu > 0) {  // a task's dimensions
      layout.nx = csv.expect_nx;
      layout.ny = std::max<int64_t>(csv.expect_ny, 0);
      layout.nu = csv.expect_nu;
    }
    if (layout.nx <= 0 || layout.nu <= 0)
      throw UsageError(source.path + ": a rows-json file needs its row layout (nx, ny, nu): give a --task, or "
                       "convert it with stablebc import --format rows-json --nx .. --nu ..");
    out.data = datasets::load_rows_json(source.path, layout);
    check_dimensions(out.data, csv, source.path, nullptr);
    Json origin = {{"file", source.path}, {"format", "rows-json"}, {"nx", layout.nx},
                   {"ny", layout.ny}, {"nu", layout.nu}};
    out.origin_json = origin.dump();
  } else {
    out.data = datasets::load_csv(source.path, csv);
  }
  if (source.demos > 0) out.data = datasets::first_episodes(out.data, source.demos);
  return out;
}

// ---- robomimic writer ------------------------------------------------------------

void save_robomimic(const datasets::Dataset& data, const RobomimicNames& names, const std::string& path) {
  data.validate();
  if (data.size() == 0) throw InputError(path + ": no demonstrations to write");
  Json kwargs = Json::parse(names.env_kwargs_json, nullptr, false);
  if (kwargs.is_discarded()) throw InternalError("save_robomimic: env_kwargs is not JSON");
  const Json env_args = {{"env_name", names.env_name}, {"env_kwargs", kwargs}};
  // Rows of each episode, episodes in order of first appearance.
  std::vector<int64_t> order;
  std::map<int64_t, std::vector<int64_t>> rows;
  for (int64_t r = 0; r < data.size(); ++r) {
    const int64_t e = data.episode[static_cast<size_t>(r)];
    if (!rows.count(e)) order.push_back(e);
    rows[e].push_back(r);
  }
  const auto x = data.x.contiguous(), y = data.y.contiguous(), u = data.u.contiguous();
  const auto state = data.state().contiguous();
  const std::string x_key = "obs/" + names.x_key, y_key = "obs/" + names.y_key;
  write_atomically(path, [&](const std::string& tmp) {
    auto f = H5File::create(tmp);
    f.create_group("data");
    f.write_integer_attribute("data", "total", data.size());
    f.write_string_attribute("data", "env_args", env_args.dump());
    // The keys to read it back with (load_data's defaults for this file): "x;y;u".
    f.write_string_attribute("data", "stablebc_keys",
                             x_key + ";" + (data.ny() > 0 ? y_key : "") + ";" + (data.nu() > 0 ? "actions" : ""));
    for (size_t i = 0; i < order.size(); ++i) {
      const auto& r = rows[order[i]];
      const auto idx = torch::tensor(r, torch::kLong);
      const int64_t n = static_cast<int64_t>(r.size());
      const std::string g = fmt::format("data/demo_{}", i);
      f.create_group(g);
      f.write_integer_attribute(g, "num_samples", n);
      auto next = torch::cat({idx.slice(0, 1), idx.slice(0, n - 1)});  // the next row; the last one repeated
      const std::pair<std::string, torch::Tensor> parts[] = {{names.x_key, x}, {names.y_key, y}};
      for (const auto& [key, t] : parts) {
        if (t.size(1) == 0) continue;
        const auto now = t.index_select(0, idx).contiguous();
        const auto then = t.index_select(0, next).contiguous();
        f.write_doubles(g + "/obs/" + key, now.data_ptr<double>(), n, t.size(1));
        f.write_doubles(g + "/next_obs/" + key, then.data_ptr<double>(), n, t.size(1));
      }
      if (data.nu() > 0) {
        const auto a = u.index_select(0, idx).contiguous();
        f.write_doubles(g + "/actions", a.data_ptr<double>(), n, data.nu());
      }
      const auto s = state.index_select(0, idx).contiguous();
      f.write_doubles(g + "/states", s.data_ptr<double>(), n, s.size(1));
      const std::vector<double> rewards(r.size(), 0.0);
      f.write_doubles(g + "/rewards", rewards.data(), n, 0);
      std::vector<int64_t> dones(r.size(), 0);
      dones.back() = 1;
      f.write_integers(g + "/dones", dones);
    }
    f.close();
  });
}

}  // namespace stablebc::sources
