#pragma once
/// \file
/// The time left in a grid, for its progress lines. The runs' own costs are
/// estimated per (task, algorithm, amount); the finished runs say how those
/// estimates compare with this machine (their training and evaluation time)
/// and what making one item of data costs. Data is counted apart from the
/// runs because several runs share one item and the first of them pays for
/// it: charged to the runs, it made the quadrotor's ETA read 40 h while its
/// expert data was being collected.
#include <cstddef>
#include <map>
#include <set>
#include <string>

namespace stablebc::experiments {

class RunEta {
 public:
  explicit RunEta(int jobs) : jobs_(jobs < 1 ? 1 : jobs) {}
  /// Data that is already there: a finished run used it, and its record
  /// counts `data_seconds` for it (the item's cost if that run made it, ~0
  /// if it loaded it), which prices the items of its kind still to make.
  void data_present(const std::string& data_id, double data_seconds = 0);
  /// A run still to do, with its estimated seconds and the data it needs.
  void planned(const std::string& data_id, double estimate_seconds);
  /// A planned run has finished: its estimate, its measured training and
  /// evaluation seconds, and the CPU seconds of its data (collected or
  /// loaded, with the task's preparation of it; ~0 for a run that only
  /// loaded what another made).
  void finished(const std::string& data_id, double estimate_seconds, double run_seconds, double data_seconds);
  /// A planned run that will not finish (it failed): its estimate leaves the
  /// time left, and its data too unless another run left needs it.
  void dropped(const std::string& data_id, double estimate_seconds);
  /// Wall seconds left on the jobs (no more jobs than runs left).
  double seconds_left() const;
  /// Data items still to make.
  size_t data_left() const;
  /// CPU seconds of the data items still to make, each at what items of its
  /// kind have cost so far (0 while none has cost a second: data_priced()).
  double data_seconds_left() const;
  /// Whether any item is known to have cost a second or more, so that
  /// data_seconds_left() is a measurement and not a 0 for want of one.
  bool data_priced() const;

 private:
  /// The kind of an item, whose cost its other items share: "expert",
  /// "dart_rounds5-10", "demos5", "subjects" (the id without its repetition
  /// or subject numbers).
  static std::string kind_of(const std::string& data_id);
  /// One run left that needed `data_id` needs it no more.
  void release(const std::string& data_id);
  /// Needed, neither present nor made yet.
  bool to_make(const std::string& data_id) const;
  /// Mean cost of the items of `kind` made so far, over those that took a
  /// second or more; for a kind not made yet, "demos<N>" costs N times the
  /// made amounts' cost per unit, any other the mean of every kind.
  double item_seconds(const std::string& kind) const;

  int jobs_;
  size_t runs_left_ = 0;
  double estimate_left_ = 0, estimate_done_ = 0, run_seconds_ = 0;
  std::map<std::string, size_t> needed_;  // item -> the runs left that need it
  std::set<std::string> present_;
  std::map<std::string, double> made_;  // item -> the largest data cost a finished run reported for it
};

}  // namespace stablebc::experiments
