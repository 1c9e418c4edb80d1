#include "stablebc/tasks/quadrotor_task.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <cmath>
#include <ostream>

#include "stablebc/common/error.h"
#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"
#include "stablebc/plot/gnuplot.h"
#include "stablebc/stats/summary.h"

namespace stablebc::tasks {
namespace {

struct Flown {
  std::vector<std::array<double, 3>> p;
  envs::FlightStatus status;
};

std::string plot_flights(const QuadrotorTaskConfig& c, const std::vector<Flown>& flights,
                         const std::string& title) {
  std::string rows;
  for (const auto& f : flights) {
    for (const auto& p : f.p) rows += fmt::format("{} {} {}\n", p[0], p[1], p[2]);
    rows += "\n\n";
  }
  std::string ok;  // 1 for a flight that reached the goal
  for (const auto& f : flights) ok += std::string(ok.empty() ? "" : ",") + (f.status == envs::FlightStatus::kReached ? "1" : "0");
  std::string cmds = plot::datablock("paths", rows);
  cmds += fmt::format("array ok[{}] = [{}]\n", std::max<size_t>(flights.size(), 1), ok.empty() ? "0" : ok);
  const double room = c.room.room;
  cmds += fmt::format("set multiplot layout 1,2 title {}\n", plot::quoted(title));
  // Panel by panel: from above (x, y) and from the side (x, z).
  const char* axis[2] = {"y", "z"};
  for (int panel = 0; panel < 2; ++panel) {
    cmds += "unset object\nunset label\n";
    int id = 1;
    for (const auto& o : c.room.obstacles)
      cmds += fmt::format("set object {} circle at {},{} size {} fc rgb '#888888' fs transparent solid 0.35 noborder\n",
                          id++, o[0], o[1 + panel], c.room.obstacle_radius);
    cmds += fmt::format("set object {} circle at {},{} size {} fc rgb '#2ca02c' fs transparent solid 0.25 border lc rgb '#2ca02c'\n",
                        id++, c.room.goal[0], c.room.goal[1 + panel], c.room.goal_radius);
    cmds += fmt::format("set label 1 'goal' at {},{} offset 0,2 center\n", c.room.goal[0], c.room.goal[1 + panel]);
    cmds += fmt::format(
        "set title {}\nset size ratio -1\nset xrange [0:{}]\nset yrange [0:{}]\n"
        "set xlabel 'x (m)'\nset ylabel '{} (m)'\n",
        plot::quoted(panel == 0 ? "from above (obstacles projected)" : "from the side (obstacles projected)"),
        room, room, axis[panel]);
    const int col = panel == 0 ? 2 : 3;
    cmds += fmt::format(
        "set key bottom right opaque box\n"
        "plot for [k=1:{}] $paths index (k-1) using 1:{} with lines lw 1.5 lc rgb (ok[k] ? '#1f77b4' : '#d62728') "
        "notitle, \\\n     NaN with lines lw 1.5 lc rgb '#1f77b4' title 'reached the goal', \\\n"
        "     NaN with lines lw 1.5 lc rgb '#d62728' title 'collided or timed out'\n",
        std::max<size_t>(flights.size(), 1), col);
  }
  cmds += "unset multiplot\n";
  return cmds;
}

}  // namespace

QuadrotorTask::QuadrotorTask(QuadrotorTaskConfig config)
    : Task([] {
        TaskInfo i;
        i.name = "quadrotor";
        i.nx = 6, i.ny = 0, i.nu = 3;
        i.x_name = "quadrotor_position_velocity", i.y_name = "env_state";
        i.algorithms = {"bc", "stable_bc", "dart", "stable_bc_discrete"};
        i.default_demos = {5, 10, 20, 40, 60, 100};
        i.tests = {{1, "action noise", "success rate", false}};
        // Demonstration d is flown from seeds of (seed, d, attempt), so the data nests.
        i.nested_demos = true;
        i.cost = {5, 0.5, 1, 6.5};  // model-based Stable-BC through the quadrotor's dynamics
        return i;
      }()),
      c_(std::move(config)) {}

datasets::Dataset QuadrotorTask::collect(int64_t demos, uint64_t seed, std::ostream* log) const {
  std::vector<ExpertFlight> flights;
  FlightCollector collector{c_, seed, {}, log, "collect quadrotor"};
  collector.run(0, demos, demos, flights);
  if (log)
    *log << fmt::format("[collect quadrotor] expert reached the goal from {} of {} starts ({:.1f}%)\n",
                        collector.successes, collector.attempts,
                        100.0 * static_cast<double>(collector.successes) / static_cast<double>(collector.attempts));
  return flights_to_dataset(flights);
}

training::TrainRunConfig QuadrotorTask::train_defaults() const {
  training::TrainRunConfig c;
  c.task = name();
  c.model_based = true;
  c.dynamics = "quadrotor";
  // The reference: (s - (2.5,2.5,2.5,0,0,0)) / (2.5,2.5,2.5,4,3,1), 6-64-64-64-3 tanh,
  // output o * (1, 0.4, 0.4) + (a_g, 0, 0); Adam 1e-3, weight decay 1e-5, 1000 epochs,
  // 80/20 split, batch = training rows / 10.
  c.hidden = {64, 64, 64};
  c.activation = models::Activation::kTanh;
  c.input_mean = {2.5, 2.5, 2.5, 0, 0, 0};
  c.input_std = {2.5, 2.5, 2.5, 4, 3, 1};
  c.output_scale = {1.0, c_.room.max_angle, c_.room.max_angle};
  c.output_offset = {c_.room.gravity, 0, 0};
  c.val_fraction = 0.2;
  c.trainer.lr = 1e-3;
  c.trainer.weight_decay = 1e-5;
  c.trainer.epochs = 1000;
  c.trainer.batch_size = 0;
  c.trainer.loss.lambda_eig = 1e-4;  // model-based lambda
  c.trainer.loss.eigen.dt = c_.room.dt;  // the discrete criterion's step: the room's Euler step
  c.trainer.log_every = 100;
  return c;
}

namespace {

// Every test flight of an evaluation, flown to its end: the rooms where they
// ended and, for the first `plotted`, the paths.
struct Flights {
  std::vector<envs::QuadrotorRoom> rooms;
  std::vector<Flown> flown;
};

// All rollouts advance together (one batched policy call per step); each has
// its own derived seed, so the result does not depend on the batching.
Flights fly(const QuadrotorTaskConfig& c, models::ExportedPolicy& policy, const EvalOptions& o, double noise) {
  const double noise_std[3] = {noise * 1.0, noise * c.room.max_angle, noise * c.room.max_angle};
  const auto lo = c.room.lower_bound(), hi = c.room.upper_bound();
  const int64_t n = o.rollouts;
  Flights f{std::vector<envs::QuadrotorRoom>(static_cast<size_t>(n), envs::QuadrotorRoom(c.room)),
            std::vector<Flown>(static_cast<size_t>(n))};
  auto& rooms = f.rooms;
  std::vector<std::mt19937_64> rngs;
  for (int64_t k = 0; k < n; ++k) {
    rngs.push_back(make_rng(o.seed, SeedPurpose::kRollout, {static_cast<uint64_t>(k)}));
    rooms[k].reset(rngs.back());
  }
  const bool keep_paths = !o.plot_path.empty();
  torch::NoGradGuard no_grad;
  std::vector<int64_t> active;
  while (true) {
    active.clear();
    for (int64_t k = 0; k < n; ++k)
      if (!rooms[k].done()) active.push_back(k);
    if (active.empty()) break;
    auto state = torch::empty({static_cast<int64_t>(active.size()), 6}, torch::kFloat32);
    float* s = state.data_ptr<float>();
    for (size_t i = 0; i < active.size(); ++i)
      for (int j = 0; j < 6; ++j) s[6 * i + j] = static_cast<float>(rooms[active[i]].state()[j]);
    const auto actions = policy.forward(state).contiguous();
    const float* a = actions.data_ptr<float>();
    for (size_t i = 0; i < active.size(); ++i) {
      const int64_t k = active[i];
      envs::QuadAction u;
      for (int j = 0; j < 3; ++j) {
        const double clean = std::clamp(static_cast<double>(a[3 * i + j]), lo[j], hi[j]);
        u[j] = clean + noise_std[j] * standard_normal(rngs[k]);
      }
      if (keep_paths && k < o.plotted) {
        const auto& x = rooms[k].state();
        f.flown[k].p.push_back({x[0], x[1], x[2]});
      }
      rooms[k].step(u);  // clipped to the bounds again inside
    }
  }
  for (int64_t k = 0; k < n; ++k) {
    f.flown[k].status = rooms[k].status();
    if (keep_paths && k < o.plotted) {
      const auto& x = rooms[k].state();
      f.flown[k].p.push_back({x[0], x[1], x[2]});
    }
  }
  return f;
}

// The success rate with its Wilson interval, the time to the goal and how
// the other flights ended.
void score(const QuadrotorTaskConfig& c, const Flights& f, double noise, EvalResult& r) {
  const int64_t n = static_cast<int64_t>(f.rooms.size());
  int64_t reached = 0, obstacle = 0, wall = 0, timeout = 0;
  double steps_to_goal = 0;
  for (const auto& room : f.rooms) {
    const auto st = room.status();
    r.scores.push_back(st == envs::FlightStatus::kReached ? 1.0 : 0.0);
    reached += st == envs::FlightStatus::kReached;
    obstacle += st == envs::FlightStatus::kObstacle;
    wall += st == envs::FlightStatus::kWall;
    timeout += st == envs::FlightStatus::kTimeout;
    if (st == envs::FlightStatus::kReached) steps_to_goal += static_cast<double>(room.t());
  }
  r.mean = stats::mean(r.scores);
  r.sem = stats::sem(r.scores);
  const auto ci = stats::wilson_interval(reached, n);
  r.details = {{"success_ci95_low", ci.low},
               {"success_ci95_high", ci.high},
               {"mean_time_to_goal_s", reached ? steps_to_goal / static_cast<double>(reached) * c.room.dt : NAN},
               {"obstacle_collisions", static_cast<double>(obstacle)},
               {"wall_collisions", static_cast<double>(wall)},
               {"timeouts", static_cast<double>(timeout)},
               {"action_noise", noise}};
}

}  // namespace

EvalResult QuadrotorTask::evaluate(models::ExportedPolicy& policy, const EvalOptions& o) const {
  check_policy(policy);
  EvalResult r;
  r.test_case = o.test_case;
  r.test_name = test_name(o.test_case);
  const double noise = o.action_noise >= 0 ? o.action_noise : c_.test_noise;
  if (!std::isfinite(noise)) throw UsageError("--action-noise must be a finite number");
  auto flights = fly(c_, policy, o, noise);
  score(c_, flights, noise, r);
  if (!o.plot_path.empty()) {
    const int64_t n = o.rollouts;
    flights.flown.resize(static_cast<size_t>(std::min(n, o.plotted)));
    plot::render_png(o.plot_path,
                     plot_flights(c_, flights.flown,
                                  fmt::format("quadrotor, action noise {}: {} of {} flights shown, success rate {:.2f}",
                                              noise, flights.flown.size(), n, r.mean)),
                     1200, 600);
  }
  return r;
}

}  // namespace stablebc::tasks
