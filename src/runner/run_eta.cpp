#include "stablebc/runner/run_eta.h"

#include <algorithm>

namespace stablebc::experiments {

// An item that took under a second was loaded (made by an earlier process,
// or found in a shared folder), not made: it says nothing of the cost of the
// items still to make.
constexpr double kLoadedSeconds = 1.0;

void RunEta::data_present(const std::string& data_id, double data_seconds) {
  present_.insert(data_id);
  if (data_seconds <= 0) return;
  auto& cost = made_[data_id];
  cost = std::max(cost, data_seconds);
}

void RunEta::planned(const std::string& data_id, double estimate_seconds) {
  estimate_left_ += estimate_seconds;
  ++runs_left_;
  ++needed_[data_id];
}

void RunEta::finished(const std::string& data_id, double estimate_seconds, double run_seconds,
                      double data_seconds) {
  estimate_left_ = std::max(0.0, estimate_left_ - estimate_seconds);
  estimate_done_ += estimate_seconds;
  run_seconds_ += run_seconds;
  if (runs_left_ > 0) --runs_left_;
  release(data_id);
  if (present_.count(data_id)) return;
  // The runs sharing an item finish in any order; the one that made it
  // reports its cost, the others only their loading.
  auto& cost = made_[data_id];
  cost = std::max(cost, data_seconds);
}

void RunEta::dropped(const std::string& data_id, double estimate_seconds) {
  estimate_left_ = std::max(0.0, estimate_left_ - estimate_seconds);
  if (runs_left_ > 0) --runs_left_;
  release(data_id);
}

void RunEta::release(const std::string& data_id) {
  const auto it = needed_.find(data_id);
  if (it != needed_.end() && --it->second == 0) needed_.erase(it);
}

std::string RunEta::kind_of(const std::string& data_id) {
  const auto rep = data_id.rfind("_rep");
  if (rep != std::string::npos) return data_id.substr(0, rep);
  return data_id.substr(0, data_id.find('_'));
}

namespace {

// The amount in a kind such as "demos500" (0 if it has none).
double amount_of(const std::string& kind) {
  if (kind.rfind("demos", 0) != 0 || kind.size() == 5) return 0;
  double amount = 0;
  for (size_t i = 5; i < kind.size(); ++i) {
    if (kind[i] < '0' || kind[i] > '9') return 0;
    amount = 10 * amount + (kind[i] - '0');
  }
  return amount;
}

}  // namespace

double RunEta::item_seconds(const std::string& kind) const {
  double all = 0, of_kind = 0, per_amount = 0, amounts = 0;
  size_t n_all = 0, n_kind = 0;
  for (const auto& [id, cost] : made_) {
    if (cost < kLoadedSeconds) continue;
    all += cost, ++n_all;
    const auto k = kind_of(id);
    if (k == kind) of_kind += cost, ++n_kind;
    if (const double a = amount_of(k); a > 0) per_amount += cost, amounts += a;
  }
  if (n_kind > 0) return of_kind / static_cast<double>(n_kind);
  // An amount not made yet (the visual task's first encoder at 1000
  // points): its items cost what the made ones cost per point or
  // demonstration, times its amount (an encoder's steps are fixed and its
  // batch grows with the points).
  if (const double a = amount_of(kind); a > 0 && amounts > 0) return per_amount / amounts * a;
  return n_all > 0 ? all / static_cast<double>(n_all) : 0.0;
}

bool RunEta::to_make(const std::string& data_id) const { return !present_.count(data_id) && !made_.count(data_id); }

size_t RunEta::data_left() const {
  size_t left = 0;
  for (const auto& [id, runs] : needed_) left += to_make(id);
  return left;
}

double RunEta::data_seconds_left() const {
  double left = 0;
  for (const auto& [id, runs] : needed_)
    if (to_make(id)) left += item_seconds(kind_of(id));
  return left;
}

bool RunEta::data_priced() const {
  return std::any_of(made_.begin(), made_.end(), [](const auto& item) { return item.second >= kLoadedSeconds; });
}

double RunEta::seconds_left() const {
  // Until a run has finished, the estimates stand as they are.
  double left = estimate_done_ > 0 ? estimate_left_ * run_seconds_ / estimate_done_ : estimate_left_;
  left += data_seconds_left();
  const size_t jobs = std::max<size_t>(1, std::min(static_cast<size_t>(jobs_), runs_left_));
  return left / static_cast<double>(jobs);
}

}  // namespace stablebc::experiments
