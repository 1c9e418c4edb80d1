#include "stablebc/datasets/dataset.h"

#include <torch/types.h>

#include <set>
#include <string>

#include "stablebc/common/error.h"

namespace stablebc::datasets {

torch::Tensor Dataset::state() const { return torch::cat({x, y}, /*dim=*/1); }

Dataset Dataset::select(const std::vector<int64_t>& rows) const {
  auto idx = torch::tensor(rows, torch::kLong);
  Dataset out;
  out.x = x.index_select(0, idx);
  out.y = y.index_select(0, idx);
  out.u = u.index_select(0, idx);
  out.episode.reserve(rows.size());
  out.t.reserve(rows.size());
  for (int64_t r : rows) {
    out.episode.push_back(episode.at(r));
    out.t.push_back(t.at(r));
  }
  return out;
}

int64_t Dataset::num_episodes() const {
  return static_cast<int64_t>(std::set<int64_t>(episode.begin(), episode.end()).size());
}

Dataset first_episodes(const Dataset& data, int64_t count) {
  std::set<int64_t> kept;
  std::vector<int64_t> rows;
  for (int64_t r = 0; r < data.size(); ++r) {
    const int64_t e = data.episode[static_cast<size_t>(r)];
    if (!kept.count(e)) {
      if (static_cast<int64_t>(kept.size()) == count) continue;
      kept.insert(e);
    }
    rows.push_back(r);
  }
  if (static_cast<int64_t>(kept.size()) < count)
    throw InputError("dataset has " + std::to_string(kept.size()) + " episodes, " +
                                std::to_string(count) + " requested");
  return data.select(rows);
}

void Dataset::validate() const {
  const int64_t n = size();
  for (const auto* tensor : {&x, &y, &u}) {
    if (!tensor->defined() || tensor->dim() != 2 || tensor->size(0) != n)
      throw InputError("dataset: x, y and u must be 2-D with " +
                                  std::to_string(n) + " rows");
    if (tensor->scalar_type() != torch::kFloat64)
      throw InputError("dataset: tensors must be float64");
  }
  if (static_cast<int64_t>(episode.size()) != n || static_cast<int64_t>(t.size()) != n)
    throw InputError("dataset: episode and t must have one entry per row");
}

Dataset make_dataset(torch::Tensor x, torch::Tensor y, torch::Tensor u,
                     std::vector<int64_t> episode, std::vector<int64_t> t) {
  Dataset d;
  const auto f64 = torch::kFloat64;
  d.x = x.to(f64).contiguous();
  const int64_t n = d.x.size(0);
  d.y = y.defined() ? y.to(f64).contiguous() : torch::zeros({n, 0}, f64);
  d.u = u.defined() ? u.to(f64).contiguous() : torch::zeros({n, 0}, f64);
  if (episode.empty()) {
    episode.resize(n);
    for (int64_t i = 0; i < n; ++i) episode[i] = i;
  }
  if (t.empty()) t.assign(n, 0);
  d.episode = std::move(episode);
  d.t = std::move(t);
  d.validate();
  return d;
}

Dataset concat(const Dataset& a, const Dataset& b) {
  if (a.size() == 0) return b;
  if (b.size() == 0) return a;
  if (a.nx() != b.nx() || a.ny() != b.ny() || a.nu() != b.nu())
    throw InputError("dataset: cannot concatenate datasets of different dimensions");
  Dataset d;
  d.x = torch::cat({a.x, b.x});
  d.y = torch::cat({a.y, b.y});
  d.u = torch::cat({a.u, b.u});
  d.episode = a.episode;
  d.episode.insert(d.episode.end(), b.episode.begin(), b.episode.end());
  d.t = a.t;
  d.t.insert(d.t.end(), b.t.begin(), b.t.end());
  return d;
}

}  // namespace stablebc::datasets
