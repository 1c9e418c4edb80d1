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

class VisualTask final : public Task {
 public:
  explicit VisualTask(VisualTaskConfig config = {}) : c_(std::move(config)) {}

  const VisualTaskConfig& config() const { return c_; }
  std::string name() const override { return "visual"; }
  int64_t nx() const override { return 2; }
  int64_t ny() const override { return static_cast<int64_t>(c_.env.image_size) * c_.env.image_size; }
  int64_t nu() const override { return 2; }
  std::vector<std::string> algorithms() const override { return {"bc", "stable_bc"}; }
  std::vector<int64_t> default_demos() const override { return {100, 250, 500, 1000}; }
  std::string data_unit() const override { return "data points"; }
  std::vector<int> test_cases() const override { return {1}; }
  std::string test_name(int test_case) const override;
  std::string metric_name() const override { return "final state error"; }
  bool lower_is_better() const override { return true; }

  /// `demos` independent (x, goal image, u) points, one episode each; point i
  /// comes from stream i, so the data is nested.
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_config(const std::string& algorithm) const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;
  bool nested_demos() const override { return true; }
  /// Trains the autoencoder on the demos' images into work_dir/autoencoder.pt
  /// (with autoencoder_report.json) unless config.encoder_path or that file
  /// already exists; then config.encoder_path names it.
  void prepare(training::TrainRunConfig& config, const datasets::Dataset& demos, const std::string& work_dir,
               std::ostream* log) const override;
  void validate_data(const datasets::Dataset& data, const std::string& source) const override;

  /// A PNG grid of the first images of `data` with their goals written under them.
  void write_contact_sheet(const datasets::Dataset& data, const std::string& png_path, int count = 24) const;

 private:
  VisualTaskConfig c_;
};

}  // namespace stablebc::tasks
