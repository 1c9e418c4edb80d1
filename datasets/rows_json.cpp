#include "stablebc/datasets/rows_json.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::datasets {

Dataset load_rows_json(const std::string& path, const RowsJsonLayout& layout) {
  if (layout.nx <= 0 || layout.ny < 0 || layout.nu <= 0)
    throw InputError(fmt::format("{}: need nx > 0, ny >= 0, nu > 0 (got {}, {}, {})", path,
                                 layout.nx, layout.ny, layout.nu));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw_input_error(path, 0, 0, "is a directory, not a JSON file");
  std::ifstream in(path);
  if (!in) throw_input_error(path, 0, 0, "cannot open file (does it exist?)");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::out_of_range& e) {  // e.g. 1e400: a number beyond double
    throw_input_error(path, 0, 0, std::string("a number is out of range: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw_input_error(path, 0, 0, std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_array()) throw_input_error(path, 0, 0, "expected a JSON list of rows");
  if (doc.empty()) throw_input_error(path, 0, 0, "empty dataset: the list has no rows");

  const int64_t width = layout.nx + layout.ny + layout.nu;
  const int64_t n = static_cast<int64_t>(doc.size());
  std::vector<double> values;
  values.reserve(static_cast<size_t>(n * width));
  for (int64_t r = 0; r < n; ++r) {
    const auto& row = doc[r];
    const std::string where = fmt::format("{}: row {}", path, r + 1);
    if (!row.is_array())
      throw InputError(where + ": expected a list of numbers");
    if (static_cast<int64_t>(row.size()) != width)
      throw InputError(fmt::format("{}: has {} values, expected nx+ny+nu = {}", where,
                                   row.size(), width));
    for (int64_t c = 0; c < width; ++c) {
      const auto& v = row[c];
      if (!v.is_number())
        throw InputError(fmt::format("{}: value {} is not a number", where, c + 1));
      const double d = v.get<double>();
      if (!std::isfinite(d))
        throw InputError(fmt::format("{}: value {} is not finite", where, c + 1));
      values.push_back(d);
    }
  }
  auto all = torch::from_blob(values.data(), {n, width}, torch::kFloat64).clone();
  std::vector<int64_t> episode(n), t(n);
  for (int64_t i = 0; i < n; ++i) {
    episode[i] = layout.steps_per_episode > 0 ? i / layout.steps_per_episode : i;
    t[i] = layout.steps_per_episode > 0 ? i % layout.steps_per_episode : 0;
  }
  return make_dataset(all.narrow(1, 0, layout.nx), all.narrow(1, layout.nx, layout.ny),
                      all.narrow(1, layout.nx + layout.ny, layout.nu), std::move(episode),
                      std::move(t));
}

void save_rows_json(const Dataset& data, const std::string& path) {
  auto all = torch::cat({data.x, data.y, data.u}, 1).contiguous();
  nlohmann::json doc = nlohmann::json::array();
  const double* p = all.data_ptr<double>();
  for (int64_t i = 0; i < all.size(0); ++i)
    doc.push_back(std::vector<double>(p + i * all.size(1), p + (i + 1) * all.size(1)));
  write_text_atomically(path, doc.dump());
}

}  // namespace stablebc::datasets
