#pragma once
/// \file
/// The time left in a grid, for its progress lines. The runs' own costs are
/// estimated per (task, algorithm, amount); the finished runs say how those
/// estimates compare with this machine (their training and evaluation time)
/// and what collecting one item of data takes. Data is counted apart from the
/// runs because several runs share one item and the first of them pays for
/// it: charged to the runs, it made the quadrotor's ETA read 40 h while its
/// expert data was being collected.
#include <set>
#include <string>

namespace stablebc::experiments {

class RunEta {
 public:
  explicit RunEta(int jobs) : jobs_(jobs < 1 ? 1 : jobs) {}
  /// Data that is already there (a finished run used it).
  void data_present(const std::string& data_id) { collected_.insert(data_id); }
  /// A run still to do, with its estimated seconds and the data it needs.
  void planned(const std::string& data_id, double estimate_seconds);
  /// A planned run has finished: its estimate, its measured training and
  /// evaluation seconds, and the seconds it spent collecting or loading data.
  void finished(const std::string& data_id, double estimate_seconds, double run_seconds, double data_seconds);
  /// Wall seconds left on `jobs` cores.
  double seconds_left() const;
  /// Data items still to make.
  size_t data_left() const;

 private:
  int jobs_;
  double estimate_left_ = 0, estimate_done_ = 0, run_seconds_ = 0;
  double data_seconds_ = 0;  // summed over the data items collected by finished runs
  size_t data_items_ = 0;    // how many items those were
  std::set<std::string> needed_, collected_;
};

}  // namespace stablebc::experiments
