#pragma once
/// \file
/// The encoders behind a task's records: where a run's configuration names
/// an encoder (the visual task's autoencoder, one per amount and repetition,
/// shared by the algorithms of that repetition), the report written beside
/// it when it was trained, `autoencoder_report.json`, says how well it
/// reconstructs its training images and fresh ones. The paper report
/// summarises those files per amount; they are small and committed with the
/// records (the encoders themselves are not).
#include <cstdint>
#include <string>
#include <vector>

#include "stablebc/runner/run_record.h"

namespace stablebc::experiments {

/// Mean and SEM over the encoders of one amount: the mean squared pixel
/// error of the reconstruction and the share (in percent) of images whose
/// decoded brightest pixel is the goal pixel, on the training images and on
/// the fresh test images.
struct EncoderCell {
  int64_t demos = 0;
  size_t encoders = 0;  ///< reports read
  size_t missing = 0;   ///< encoders named by records whose report is not there
  double train_mse = 0, train_mse_sem = 0, train_hit = 0, train_hit_sem = 0;
  double test_mse = 0, test_mse_sem = 0, test_hit = 0, test_hit_sem = 0;
};

/// The cells of the encoders that `records` (of the results folder `folder`)
/// name, each encoder counted once however many runs share it; by amount.
/// Empty if no record names an encoder. InputError naming the file for a
/// report that is not JSON or lacks a field, or whose values are not finite
/// (a share outside [0, 1] too).
std::vector<EncoderCell> encoder_cells(const std::string& folder, const std::vector<RunRecord>& records);

/// A markdown section with the cells' table ("" without cells); `unit`
/// names the amounts (e.g. "data points").
std::string encoder_markdown(const std::string& task, const std::string& unit, const std::vector<EncoderCell>& cells);

}  // namespace stablebc::experiments
