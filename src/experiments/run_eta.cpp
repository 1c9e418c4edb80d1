#include "stablebc/experiments/run_eta.h"

#include <algorithm>

namespace stablebc::experiments {

void RunEta::planned(const std::string& data_id, double estimate_seconds) {
  estimate_left_ += estimate_seconds;
  needed_.insert(data_id);
}

void RunEta::finished(const std::string& data_id, double estimate_seconds, double run_seconds,
                      double data_seconds) {
  estimate_left_ = std::max(0.0, estimate_left_ - estimate_seconds);
  estimate_done_ += estimate_seconds;
  run_seconds_ += run_seconds;
  if (collected_.insert(data_id).second) {  // the first run on this item made it (or waited for it)
    data_seconds_ += data_seconds;
    ++data_items_;
  }
}

size_t RunEta::data_left() const {
  size_t left = 0;
  for (const auto& id : needed_) left += collected_.count(id) == 0;
  return left;
}

double RunEta::seconds_left() const {
  // Until a run has finished, the estimates stand as they are.
  const double runs = estimate_done_ > 0 ? estimate_left_ * run_seconds_ / estimate_done_ : estimate_left_;
  const double per_item = data_items_ > 0 ? data_seconds_ / static_cast<double>(data_items_) : 0.0;
  return (runs + per_item * static_cast<double>(data_left())) / jobs_;
}

}  // namespace stablebc::experiments
