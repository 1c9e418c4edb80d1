#pragma once
/// \file
/// The visual point-mass task of the paper (spec section 3): the robot knows
/// its position x but sees its goal only as a 21x21 image y. An autoencoder
/// (models/autoencoder.h) is trained on the images first and frozen; the
/// policy pi(x, E(y)) is trained with BC or model-free Stable-BC, the A2 block
/// taken with respect to the code z = E(y). Metric: final distance to the goal.
#include <string>

#include "stablebc/envs/point_mass.h"
#include "stablebc/tasks/task.h"
#include "stablebc/training/autoencoder_training.h"

namespace stablebc::tasks {

struct VisualTaskConfig {
  envs::PointMassConfig env;
  training::AutoencoderTrainOptions autoencoder;  ///< the spec: Adam 1e-4, 4000 epochs, batch N / 10
  int64_t autoencoder_test_images = 1000;         ///< fresh images for the autoencoder's report
};

class VisualTask final : public Task, public DataPreview {
 public:
  explicit VisualTask(VisualTaskConfig config = {});

  const VisualTaskConfig& config() const { return c_; }

  /// `demos` independent (x, goal image, u) points, one episode each; point i
  /// is drawn from the seed derived from (seed, i), so the data is nested.
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_defaults() const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;
  /// Trains the autoencoder on the demos' images into work_dir/autoencoder.pt
  /// (with autoencoder_report.json) unless config.encoder_path or that file
  /// already exists; then config.encoder_path names it.
  void prepare(training::TrainRunConfig& config, const datasets::Dataset& demos, const std::string& work_dir,
               std::ostream* log) const override;
  /// work_dir/autoencoder.pt is there (prepare() saves it last).
  bool prepared(const std::string& work_dir) const override;
  void validate_data(const datasets::Dataset& data, const std::string& source) const override;

  /// A PNG grid of the first images of `data` with their goals written under them.
  void write_preview(const datasets::Dataset& data, const std::string& png_path, int count = 24) const override;
  const DataPreview* data_preview() const override { return this; }

 private:
  VisualTaskConfig c_;
};

}  // namespace stablebc::tasks
