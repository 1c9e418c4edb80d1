#include "stablebc/tasks/intersection_task.h"

#include <fmt/format.h>
#include <torch/types.h>

#include "stablebc/common/random.h"
#include "stablebc/experts/intersection_expert.h"
#include "stablebc/plot/gnuplot.h"
#include "stablebc/stats/summary.h"

namespace stablebc::tasks {
namespace {

struct Trajectory {
  std::vector<envs::Vec2> car, human;
};

std::string plot_rollouts(const envs::IntersectionConfig& c, const std::vector<Trajectory>& paths,
                          const std::string& title) {
  std::string cmds;
  std::string rows;
  for (size_t k = 0; k < paths.size(); ++k) {
    for (size_t i = 0; i < paths[k].car.size(); ++i)
      rows += fmt::format("{} {} {} {}\n", paths[k].car[i].x, paths[k].car[i].y, paths[k].human[i].x,
                          paths[k].human[i].y);
    rows += "\n\n";  // gnuplot index separator: one block per rollout
  }
  cmds += plot::datablock("paths", rows);
  cmds += fmt::format(
      "set title {}\nset size ratio -1\nset xrange [-16:16]\nset yrange [-16:16]\n"
      "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset key top left opaque box\n"
      // the two roads crossing at the origin
      "set object 1 rect from -16,-1.5 to 16,1.5 fc rgb '#eeeeee' fs solid noborder behind\n"
      "set object 2 rect from -1.5,-16 to 1.5,16 fc rgb '#eeeeee' fs solid noborder behind\n"
      "set label 1 'car goal' at {},{} offset 1,1\nset label 2 'human goal' at {},{} offset 1,1\n",
      plot::quoted(title), c.car_goal.x, c.car_goal.y, c.human_goal.x, c.human_goal.y);
  cmds += fmt::format(
      "plot for [k=0:{}] $paths index k using 1:2 with linespoints pt 7 ps 0.4 lc rgb '#1f77b4' "
      "title (k==0 ? 'autonomous car (policy)' : ''), \\\n"
      "     for [k=0:{}] $paths index k using 3:4 with linespoints pt 5 ps 0.4 lc rgb '#d62728' "
      "title (k==0 ? 'human car' : ''), \\\n"
      "     '+' using ({}):({}) every ::0::0 with points pt 3 ps 3 lc rgb '#1f77b4' notitle, \\\n"
      "     '+' using ({}):({}) every ::0::0 with points pt 3 ps 3 lc rgb '#d62728' notitle\n",
      paths.size() - 1, paths.size() - 1, c.car_goal.x, c.car_goal.y, c.human_goal.x, c.human_goal.y);
  return cmds;
}

}  // namespace

IntersectionTask::IntersectionTask(envs::IntersectionConfig env)
    : Task([] {
        TaskInfo i;
        i.name = "intersection";
        i.nx = 2, i.ny = 2, i.nu = 2;
        i.x_name = "robot_car_position", i.y_name = "human_car_position";
        i.algorithms = {"bc", "stable_bc", "ccil", "ccil_stable_bc", "ccil_learned", "ccil_learned_stable_bc",
                        "bc_state_noise", "stable_bc_discrete"};
        i.default_algorithms = {"bc", "stable_bc", "ccil", "ccil_stable_bc"};
        i.default_demos = {2, 5, 10, 20};
        i.paper_curve = "intersection_paper.csv";
        i.cost = {12, 1.8, 0.5, 2.6};
        i.tests = {{1, "as trained", "total cost", true},
                   {2, "human ignores the car", "total cost", true},
                   {3, "car starts outside the training region", "total cost", true}};
        return i;
      }()),
      env_(env) {}

datasets::Dataset IntersectionTask::collect(int64_t demos, uint64_t seed, std::ostream*) const {
  const int64_t steps = env_.steps, n = demos * steps;
  auto x = torch::empty({n, 2}, torch::kFloat64), y = torch::empty({n, 2}, torch::kFloat64),
       u = torch::empty({n, 2}, torch::kFloat64);
  double *xp = x.data_ptr<double>(), *yp = y.data_ptr<double>(), *up = u.data_ptr<double>();
  std::vector<int64_t> episode(n), t(n);
  envs::Intersection env(env_, envs::IntersectionTest::kAsTrained);
  for (int64_t d = 0; d < demos; ++d) {
    auto rng = make_rng(seed, SeedPurpose::kDemonstration, {static_cast<uint64_t>(d)});
    env.reset(rng);
    while (!env.done()) {
      const int64_t r = d * steps + env.t();
      const auto a = experts::intersection_car_action(env, rng);
      xp[2 * r] = env.car().x, xp[2 * r + 1] = env.car().y;
      yp[2 * r] = env.human().x, yp[2 * r + 1] = env.human().y;
      up[2 * r] = a.x, up[2 * r + 1] = a.y;
      episode[r] = d;
      t[r] = env.t();
      env.step(a, rng);
    }
  }
  return datasets::make_dataset(x, y, u, episode, t);
}

training::TrainRunConfig IntersectionTask::train_defaults() const {
  training::TrainRunConfig c;
  c.task = name();
  c.dynamics = "single_integrator";
  // The reference: 4-64-64-2 ReLU on raw positions, Adam 1e-4, 4000 epochs, batch N/10.
  c.hidden = {64, 64};
  c.activation = models::Activation::kReLU;
  c.normalization = training::InputNormalization::kNone;
  c.trainer.lr = 1e-4;
  c.trainer.epochs = 4000;
  c.trainer.batch_size = 0;
  c.trainer.loss.lambda_a2 = 0.1;
  c.trainer.loss.lambda_eig = 10.0;
  c.trainer.log_every = 500;
  return c;
}

EvalResult IntersectionTask::evaluate(models::ExportedPolicy& policy, const EvalOptions& o) const {
  check_policy(policy);
  const auto test = envs::parse_intersection_test(o.test_case);
  EvalResult r;
  r.test_case = o.test_case;
  r.test_name = test_name(o.test_case);
  std::vector<Trajectory> plotted;
  torch::NoGradGuard no_grad;
  envs::Intersection env(env_, test);
  auto state = torch::empty({1, 4}, torch::kFloat32);
  float* s = state.data_ptr<float>();
  for (int64_t k = 0; k < o.rollouts; ++k) {
    // The same starts and human draws for every policy given the same seed.
    auto rng = make_rng(o.seed, SeedPurpose::kRollout, {static_cast<uint64_t>(o.test_case), static_cast<uint64_t>(k)});
    env.reset(rng);
    Trajectory path;
    double total = 0;
    while (!env.done()) {
      s[0] = static_cast<float>(env.car().x), s[1] = static_cast<float>(env.car().y);
      s[2] = static_cast<float>(env.human().x), s[3] = static_cast<float>(env.human().y);
      const auto a = policy.forward(state).contiguous();
      const float* ap = a.data_ptr<float>();
      const envs::Vec2 u{ap[0], ap[1]};
      path.car.push_back(env.car());
      path.human.push_back(env.human());
      total += env.step(u, rng);  // clipped to ||u|| <= 1 inside
    }
    path.car.push_back(env.car());
    path.human.push_back(env.human());
    if (static_cast<int64_t>(plotted.size()) < o.plotted) plotted.push_back(std::move(path));
    r.scores.push_back(total);
  }
  r.mean = stats::mean(r.scores);
  r.sem = stats::sem(r.scores);
  if (!o.plot_path.empty())
    plot::render_png(o.plot_path,
                     plot_rollouts(env_, plotted,
                                   fmt::format("intersection, test {} ({}): {} rollouts, mean cost {:.2f}",
                                               o.test_case, r.test_name, plotted.size(), r.mean)),
                     720, 640);
  return r;
}

}  // namespace stablebc::tasks
