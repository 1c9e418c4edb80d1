// Model-based Stable-BC with your own robot's dynamics: implement
// stablebc::dynamics::Dynamics with f(x, u) as a torch function, and the loss
// penalises unstable eigenvalues of A = d f(x, pi(x)) / dx (paper Eq. 7).
//
// The robot here is a pendulum held upright by a torque: x = (angle from
// upright [rad], angular velocity [rad/s]), u = torque per inertia [rad/s^2].
// An expert PD controller gives three short demonstrations; BC and Stable-BC
// learn from them and are tested from wider starts than the expert showed.
//
//   custom_dynamics [epochs]
#include <stablebc/datasets/dataset.h>
#include <stablebc/dynamics/dynamics.h>
#include <stablebc/models/policy.h>
#include <stablebc/training/stability_report.h>
#include <stablebc/training/trainer.h>
#include <torch/torch.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>

namespace {

constexpr double kGravityOverLength = 9.81;  // g / l [1/s^2]
constexpr double kDamping = 0.1;             // viscous friction [1/s]
constexpr double kDt = 0.02;                 // integration step [s]

// Your dynamics: differentiable in x and u, batched over rows.
class UprightPendulum final : public stablebc::dynamics::Dynamics {
 public:
  std::string name() const override { return "upright_pendulum"; }
  int64_t nx() const override { return 2; }
  int64_t nu() const override { return 1; }
  // x [B, 2], u [B, 1] -> x_dot [B, 2]
  torch::Tensor f(const torch::Tensor& x, const torch::Tensor& u) const override {
    const auto angle = x.select(1, 0), rate = x.select(1, 1);
    const auto accel = kGravityOverLength * torch::sin(angle) - kDamping * rate + u.select(1, 0);
    return torch::stack({rate, accel}, 1);
  }
};

double expert(double angle, double rate) { return -20.0 * angle - 6.0 * rate; }

// Euler steps of the true pendulum under `control` from (angle, rate).
template <class Control>
void simulate(double& angle, double& rate, int steps, Control control) {
  for (int k = 0; k < steps; ++k) {
    const double u = control(angle, rate);
    const double accel = kGravityOverLength * std::sin(angle) - kDamping * rate + u;
    angle += kDt * rate;
    rate += kDt * accel;
  }
}

}  // namespace

int main(int argc, char** argv) {
  namespace sb = stablebc;
  const int64_t epochs = argc > 1 ? std::stol(argv[1]) : 300;
  std::mt19937 rng(7);
  try {
    // Three demonstrations of 2 s from small tilts.
    std::uniform_real_distribution<double> tilt(-0.3, 0.3);
    std::vector<double> xs, us;
    std::vector<int64_t> episode, t;
    for (int64_t d = 0; d < 3; ++d) {
      double angle = tilt(rng), rate = tilt(rng);
      for (int64_t k = 0; k < 100; ++k) {
        xs.insert(xs.end(), {angle, rate});
        us.push_back(expert(angle, rate));
        episode.push_back(d), t.push_back(k);
        simulate(angle, rate, 1, expert);
      }
    }
    const int64_t n = static_cast<int64_t>(us.size());
    const auto data = sb::datasets::make_dataset(
        torch::tensor(xs, torch::kFloat64).view({n, 2}), torch::zeros({n, 0}, torch::kFloat64),
        torch::tensor(us, torch::kFloat64).view({n, 1}), episode, t);

    // Test starts: tilts up to twice what the expert showed.
    std::uniform_real_distribution<double> wide(-0.6, 0.6);
    std::vector<std::pair<double, double>> starts(200);
    for (auto& s : starts) s = {wide(rng), wide(rng)};

    const UprightPendulum pendulum;
    for (const auto form : {sb::loss::LossForm::kBC, sb::loss::LossForm::kModelBased}) {
      sb::models::Policy policy(
          sb::models::PolicyOptions(2, 0, 1).hidden({32, 32}).activation(sb::models::Activation::kTanh));
      policy->reset_parameters(sb::models::make_generator(1));
      sb::training::TrainerOptions options;
      options.loss.form = form;
      options.loss.lambda_eig = 1.0;
      options.lr = 1e-3;
      options.epochs = epochs;
      options.seed = 1;
      options.log_every = 0;
      sb::training::Trainer(policy, &pendulum, options, nullptr).fit(data, {});

      int upright = 0;
      {
        torch::NoGradGuard no_grad;
        auto act = [&policy](double angle, double rate) {
          return policy->forward(torch::tensor({{angle, rate}}, torch::kFloat32)).item<double>();
        };
        for (auto [angle, rate] : starts) {
          simulate(angle, rate, 250, act);  // 5 s
          upright += std::fabs(angle) < 0.05 && std::isfinite(angle);
        }
      }
      const auto report = sb::training::stability_report(
          [&policy](const torch::Tensor& s) { return policy->forward(s.to(torch::kFloat32)).to(s.scalar_type()); },
          pendulum, data);
      std::cout << sb::loss::to_string(form) << ": upright after 5 s from " << upright << " of "
                << starts.size() << " wide starts; on the demonstrations:\n"
                << sb::training::report_table(report) << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "custom_dynamics: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
