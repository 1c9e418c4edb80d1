#pragma once
/// \file
/// What some tasks offer beyond the Task interface. A task returns a pointer to
/// itself from Task::subject_recordings(), round_collection(),
/// expert_evaluation() or data_preview() when it has the capability, null otherwise; the command line
/// and the experiment runner ask for it instead of testing the task's type.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"

namespace stablebc::tasks {

struct EvalOptions;
struct EvalResult;

/// How take_amount draws its rows from the recordings.
enum class Draw {
  kWithReplacement,     ///< the reference's random.choices: an equal share of the rows from each recording
  kWithoutReplacement,  ///< distinct rows of the pooled recordings, in time order (this project until 0.3)
};
/// "with_replacement" or "without_replacement"; UsageError otherwise.
Draw parse_draw(const std::string& name);
std::string to_string(Draw draw);

/// Demonstrators whose recordings are kept apart (air hockey's players, the
/// paper's subjects): each subject is recorded once; repetition `rep` at data
/// amount `amount` trains on the pooled recordings of subjects_for(amount,
/// rep), from which take_amount draws `amount` (e.g. seconds of rows).
class SubjectRecordings {
 public:
  virtual ~SubjectRecordings() = default;
  virtual int64_t subjects() const = 0;
  virtual std::vector<int64_t> subjects_for(int64_t amount, int64_t rep) const = 0;
  /// The amount recorded per subject when none is asked for.
  virtual int64_t recording_amount() const = 0;
  /// `amount` of subject `subject`'s (0-based) demonstrations; progress to `log` (may be null).
  virtual datasets::Dataset record_subject(int64_t subject, int64_t amount, uint64_t seed,
                                           std::ostream* log) const = 0;
  /// `amount` drawn from `recordings` (those of subjects_for, in its order),
  /// their episode ids kept apart. InputError naming `source` when a
  /// recording holds less than its share (or the pool less than `amount`).
  virtual datasets::Dataset take_amount(const std::vector<datasets::Dataset>& recordings, int64_t amount,
                                        uint64_t seed, Draw draw, const std::string& source) const = 0;
  /// The subject itself in the policies' test protocol, for comparison.
  virtual EvalResult evaluate_subject(int64_t subject, const EvalOptions& options) const = 0;
};

/// Expert data collected in rounds with noise injected into the executed
/// action, estimated from a learner trained after each round (DART).
class RoundCollection {
 public:
  virtual ~RoundCollection() = default;
  /// The rounds used for `demos` demonstrations when run alone (ascending; the last is demos).
  virtual std::vector<int64_t> rounds_for(int64_t demos) const = 0;
  /// Rounds ending at each count of `rounds` (ascending; the last is the
  /// total); the first d episodes are the result for the rounds up to d.
  /// Intermediate learners go to `work_dir`; learner_epochs > 0 overrides
  /// their training epochs.
  virtual datasets::Dataset collect_rounds(const std::vector<int64_t>& rounds, uint64_t seed,
                                           const std::string& work_dir, int64_t learner_epochs,
                                           std::ostream* log) const = 0;
};

/// A scripted expert that can be rolled out in the policies' own test
/// protocol (the arm's demonstrator without its noise and style), to set a
/// policy's success beside what the demonstrator itself reaches.
class ExpertEvaluation {
 public:
  virtual ~ExpertEvaluation() = default;
  virtual EvalResult evaluate_expert(const EvalOptions& options) const = 0;
};

/// A picture of a dataset's observations (the visual task's goal images).
class DataPreview {
 public:
  virtual ~DataPreview() = default;
  /// A PNG of the first `count` observations of `data`.
  virtual void write_preview(const datasets::Dataset& data, const std::string& png_path,
                             int count = 24) const = 0;
};

}  // namespace stablebc::tasks
