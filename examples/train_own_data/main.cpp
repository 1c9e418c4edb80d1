// Behavior cloning on your own robot's log, through the StableBC C++ API:
// load a CSV of your own layout, train BC and Stable-BC, print how stable each
// policy's closed loop is on the logged states, export both for deployment.
//
//   train_own_data [robot_log.csv] [out_dir]
//
// writes out_dir/bc/policy.pt and out_dir/stable_bc/policy.pt (TorchScript:
// forward(state[B, 4]) -> velocity command[B, 2]; see ../deploy_policy).
#include <stablebc/datasets/csv_format.h>
#include <stablebc/dynamics/single_integrator.h>
#include <stablebc/training/stability_report.h>
#include <stablebc/training/train_run.h>

#include <iostream>
#include <string>

int main(int argc, char** argv) {
  namespace sb = stablebc;
  const std::string log_path = argc > 1 ? argv[1] : EXAMPLE_DIR "/robot_log.csv";
  const std::string out_dir = argc > 2 ? argv[2] : "own_robot";
  try {
    // The log's layout: the base position is the robot state x, the goal is
    // the environment state y, the commanded velocity is the action u.
    sb::datasets::CsvLoadOptions layout;
    layout.columns.x = {"pos_x", "pos_y"};
    layout.columns.y = {"goal_x", "goal_y"};
    layout.columns.u = {"cmd_vx", "cmd_vy"};
    layout.columns.episode = "run";
    layout.columns.t = "step";
    const sb::datasets::Dataset data = sb::datasets::load_csv(log_path, layout);
    std::cout << data.size() << " rows, " << data.num_episodes() << " runs from " << log_path << "\n";

    // The base follows its velocity command: x_dot = u.
    const sb::dynamics::SingleIntegrator base(2);
    for (const std::string algorithm : {"bc", "stable_bc"}) {
      sb::training::TrainRunConfig config;
      config.task = "own_robot";
      config.loss = sb::training::parse_loss(algorithm);  // stable_bc: the model-free loss (paper Eq. 11)
      // The paper's lambda1 = 0.1 on ||dpi/dy|| weakens the base's pull towards
      // the goal (y) on this robot; 0.01 keeps it and still stabilises x.
      config.trainer.loss.lambda_a2 = 0.01;
      config.dynamics = base.name();
      config.trainer.epochs = 500;
      config.trainer.lr = 1e-3;
      config.trainer.log_every = 0;
      config.seed = 1;
      config.out_dir = out_dir + "/" + algorithm;
      const auto run = sb::training::run_training(config, data, &std::cout);

      auto policy = run.policy;
      const auto report = sb::training::stability_report(
          [&policy](const torch::Tensor& s) { return policy->forward(s.to(torch::kFloat32)).to(s.scalar_type()); }, base, data);
      std::cout << "\n" << algorithm << ": final MSE " << run.history.back().mse << ", policy "
                << run.policy_path << "\n"
                << sb::training::report_table(report);
    }
  } catch (const std::exception& e) {
    std::cerr << "train_own_data: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
