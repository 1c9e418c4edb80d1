#include "stablebc/tasks/arm_task.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "stablebc/common/error.h"
#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"
#include "stablebc/plot/image_file.h"
#include "stablebc/stats/summary.h"
#include "stablebc/tasks/arm_film.h"
#include "stablebc/tasks/dart_rounds.h"

namespace stablebc::tasks {
namespace {

using envs::Joints;
using envs::Vec3;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
double distance(const Vec3& a, const Vec3& b) { return norm(sub(a, b)); }

Vec3 uniform_in(const Box3& b, std::mt19937_64& rng) {
  return {uniform_between(rng, b.lo[0], b.hi[0]), uniform_between(rng, b.lo[1], b.hi[1]), uniform_between(rng, b.lo[2], b.hi[2])};
}

Vec3 random_direction(std::mt19937_64& rng) {
  while (true) {
    const Vec3 v{standard_normal(rng), standard_normal(rng), standard_normal(rng)};
    const double n = norm(v);
    if (n > 1e-6) return {v[0] / n, v[1] / n, v[2] / n};
  }
}

// Joints kept a little inside their limits (a start at a limit cannot move one way).
Joints inside_limits(Joints q) {
  for (size_t i = 0; i < q.size(); ++i)
    q[i] = std::clamp(q[i], envs::PandaModel::q_min[i] + 0.05, envs::PandaModel::q_max[i] - 0.05);
  return q;
}

const Vec3 kShoulder{0, 0, 0.333};

// What a rollout controller is: the actions of every live simulation at a control step.
using BatchController =
    std::function<void(const std::vector<std::unique_ptr<envs::ArmSim>>& sims, int64_t step, std::vector<Joints>& u)>;

// The tool path and a few arm poses of a drawn rollout.
struct Drawn {
  std::vector<Vec3> path;
  std::vector<envs::ArmPose> poses;  // at the start, every second and the end
  int push_step = -1;
  ArmScene scene;
  ArmOutcome outcome;
};

void write_rollouts_png(const std::vector<Drawn>& drawn, double obstacle_radius, const std::string& title,
                        const std::string& path) {
  // Two views side by side: from above (x forward, y left) and from the side (x, z).
  const double scale = 420;  // px per m
  const int w = 520, h = 480, header = 30;
  cv::Mat img(h + header, 2 * w, CV_8UC3, cv::Scalar(255, 255, 255));
  struct View {
    int x0;
    int axis_v;  // 1: y (top view), 2: z (side view)
    double v_mid;
  };
  const View views[2] = {{0, 1, 0.0}, {w, 2, 0.5}};
  auto to_px = [&](const View& v, const Vec3& p) {
    const double u = (p[0] + 0.15) * scale;
    const double r = (v.v_mid - p[static_cast<size_t>(v.axis_v)]) * scale + h / 2.0;
    return cv::Point(v.x0 + static_cast<int>(std::lround(u)), header + static_cast<int>(std::lround(r)));
  };
  const cv::Scalar colours[6] = {{180, 100, 30}, {40, 140, 40}, {30, 120, 220}, {150, 60, 150}, {20, 160, 170},
                                 {90, 90, 90}};
  for (const auto& v : views) {
    cv::rectangle(img, cv::Rect(v.x0 + 2, header + 2, w - 4, h - 4), cv::Scalar(200, 200, 200), 1);
    cv::putText(img, v.axis_v == 1 ? "from above (x forward, y left)" : "from the side (x forward, z up)",
                cv::Point(v.x0 + 8, header + 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
    if (v.axis_v == 2) cv::line(img, to_px(v, {-0.15, 0, 0}), to_px(v, {0.8, 0, 0}), cv::Scalar(120, 120, 120), 1);
    for (size_t k = 0; k < drawn.size(); ++k) {
      const auto& d = drawn[k];
      const auto colour = colours[k % 6];
      cv::circle(img, to_px(v, d.scene.obstacle), static_cast<int>(std::lround(obstacle_radius * scale)),
                 cv::Scalar(70, 70, 220), k == 0 ? cv::FILLED : 1, cv::LINE_AA);
      cv::drawMarker(img, to_px(v, d.scene.goal), colour, cv::MARKER_CROSS, 14, 2);
      for (size_t i = 1; i < d.path.size(); ++i)
        cv::line(img, to_px(v, d.path[i - 1]), to_px(v, d.path[i]), colour, 2, cv::LINE_AA);
      if (d.push_step >= 0 && static_cast<size_t>(d.push_step) < d.path.size())
        cv::drawMarker(img, to_px(v, d.path[static_cast<size_t>(d.push_step)]), cv::Scalar(0, 0, 0),
                       cv::MARKER_TILTED_CROSS, 12, 2);
      if (k != 0) continue;
      // The first rollout's arm: links as thick lines, lighter for earlier poses.
      for (size_t s = 0; s < d.poses.size(); ++s) {
        const double shade = d.poses.size() > 1 ? static_cast<double>(s) / static_cast<double>(d.poses.size() - 1) : 1;
        const cv::Scalar c(220 - 150 * shade, 220 - 150 * shade, 220 - 150 * shade);
        for (const auto& cap : envs::arm_capsules()) {
          const Vec3 a = cap.from < 0 ? Vec3{0, 0, 0} : d.poses[s].point[static_cast<size_t>(cap.from)];
          cv::line(img, to_px(v, a), to_px(v, d.poses[s].point[static_cast<size_t>(cap.to)]), c,
                   std::max(2, static_cast<int>(std::lround(cap.radius * scale * 0.6))), cv::LINE_AA);
        }
      }
    }
  }
  cv::putText(img, title, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  plot::write_png(img, path);
}

}  // namespace

bool Box3::contains(const Vec3& p) const {
  for (size_t a = 0; a < 3; ++a)
    if (p[a] < lo[a] || p[a] > hi[a]) return false;
  return true;
}

ArmTask::ArmTask(envs::ArmMode mode, ArmTaskConfig config)
    : Task([mode, &config] {
        TaskInfo i;
        const bool velocity = mode == envs::ArmMode::kVelocity;
        i.name = velocity ? "arm" : "arm_acceleration";
        i.nx = velocity ? 7 : 14, i.ny = 6, i.nu = 7;
        i.x_name = velocity ? "joint_positions" : "joint_state";
        i.y_name = "goal_and_obstacle";
        i.algorithms = velocity ? std::vector<std::string>{"bc", "stable_bc", "ccil", "ccil_stable_bc", "dart"}
                                : std::vector<std::string>{"bc", "stable_bc"};
        i.default_demos = {5, 10, 20, 50, 100};
        i.nested_demos = true;
        i.tests = {{1, "as trained", "success rate", false},
                   {2, "starts outside the training region", "success rate", false},
                   {3, "pushed for 0.2 s", "success rate", false},
                   {4, "goals and obstacles outside the training box", "success rate", false}};
        // Fitted to the 350 runs of the arm grid (0.6.0; training and evaluation,
        // 500 epochs, 4 x 100 rollouts): BC 10 s at 5 demonstrations to 34 s at
        // 100; Stable-BC 7.5x BC at 100 in velocity mode, 14.5x in acceleration
        // mode. The whole grid: 12.1 CPU-hours modelled, 12.0 measured.
        i.cost = {9, 0.25, 1, velocity ? 8.0 : 14.0};
        i.pool_format = "robomimic";  // a robot team's demonstration files
        i.eval_backend = "runtime";    // the control loops' runtime
        i.has_camera = true;           // MuJoCo's renderer: eval --video
        i.data_context.step = config.arm.period();  // x(t+1) = x(t) + u / 20 Hz (velocity mode)
        i.data_context.state_noise = 0.03;  // rad: CCIL's joint perturbation
        return i;
      }()),
      c_(std::move(config)) {
  c_.arm.mode = mode;
  const bool boxes = [&] {
    for (size_t a = 0; a < 3; ++a)
      if (!(c_.goal_box.lo[a] < c_.goal_box.hi[a] && c_.wide_box.lo[a] < c_.wide_box.hi[a])) return false;
    return true;
  }();
  if (!boxes || !(c_.episode_seconds > 0 && c_.push_from >= 0 && c_.push_to >= c_.push_from && c_.push_seconds >= 0 &&
                  c_.outside_min <= c_.outside_max && c_.start_spread >= 0 && c_.success_distance > 0))
    throw InputError(name() + ": inconsistent task config (boxes lo < hi, episode > 0, push window from <= to, "
                              "outside_min <= outside_max, success distance > 0)");
}

int64_t ArmTask::steps() const { return static_cast<int64_t>(std::llround(c_.episode_seconds * c_.arm.control_hz)); }

ArmScene ArmTask::draw_scene(int test_case, std::mt19937_64& rng) const {
  test(test_case);  // a valid one
  ArmScene s;
  const auto ready = experts::arm_ready_posture();
  for (size_t i = 0; i < s.start.size(); ++i) {
    if (test_case == 2) {
      const double sign = uniform01(rng) < 0.5 ? -1.0 : 1.0;
      s.start[i] = ready[i] + sign * uniform_between(rng, c_.outside_min, c_.outside_max);
    } else {
      s.start[i] = ready[i] + uniform_between(rng, -c_.start_spread, c_.start_spread);
    }
  }
  s.start = inside_limits(s.start);
  const auto start_pose = envs::panda_forward_kinematics(s.start, c_.arm.tool);
  const Vec3 p0 = start_pose.point[8];
  s.near_path = uniform01(rng) < c_.near_path_probability;
  // An obstacle in the way needs a path long enough to hold it clear of the
  // start and of the goal: such scenes draw their goal until it is.
  for (int attempt = 0; attempt < 100; ++attempt) {
    if (test_case == 4) {
      int tries = 0;
      do {
        if (++tries > 10000)
          throw InputError(fmt::format("{}: no test-4 goal in the wide box outside the goal box within {} m of the "
                                       "shoulder after 10000 draws; check wide_box, goal_box and reach",
                                       name(), c_.reach));
        s.goal = uniform_in(c_.wide_box, rng);
      } while (c_.goal_box.contains(s.goal) || distance(s.goal, kShoulder) > c_.reach);
    } else {
      s.goal = uniform_in(c_.goal_box, rng);
    }
    if (!s.near_path || distance(s.goal, p0) >= c_.near_path_length) break;
  }
  const Vec3 line = sub(s.goal, p0);
  const double len = std::max(norm(line), 1e-9);
  bool placed = false;
  for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
    const double along = uniform_between(rng, 0.4, 0.6);
    // a direction across the path
    Vec3 n = random_direction(rng);
    const double proj = (n[0] * line[0] + n[1] * line[1] + n[2] * line[2]) / len;
    for (size_t a = 0; a < 3; ++a) n[a] -= proj * line[a] / len;
    const double nn = norm(n);
    if (nn < 1e-6) continue;
    const double offset = s.near_path ? uniform_between(rng, 0.0, c_.near_offset) : uniform_between(rng, c_.far_offset_min, c_.far_offset_max);
    for (size_t a = 0; a < 3; ++a) s.obstacle[a] = p0[a] + along * line[a] + offset * n[a] / nn;
    // The hand and wrist stand about 0.35 m above the tool point at the goal: the obstacle leaves them room.
    const double column = envs::segment_distance(s.obstacle, s.goal, {s.goal[0], s.goal[1], s.goal[2] + 0.35});
    placed = distance(s.obstacle, s.goal) >= c_.goal_keepout && column >= c_.arm.obstacle_radius + 0.09 &&
             envs::arm_clearance(start_pose, s.obstacle, c_.arm.obstacle_radius) >= c_.start_clearance &&
             s.obstacle[2] >= c_.arm.obstacle_radius + 0.02;
  }
  if (!placed) s.obstacle = {-0.4, 0.6, 0.3}, s.near_path = false;  // out of the way, behind the robot
  if (test_case == 3) {
    const int first = static_cast<int>(std::lround(c_.push_from * c_.arm.control_hz));
    const int last = static_cast<int>(std::lround(c_.push_to * c_.arm.control_hz));
    s.push_step = first + static_cast<int>(uniform_below(rng, static_cast<uint64_t>(last - first + 1)));
    const Vec3 dir = random_direction(rng);
    s.push_force = {c_.push_force * dir[0], c_.push_force * dir[1], c_.push_force * dir[2]};
  }
  return s;
}

std::vector<double> ArmTask::robot_state(const envs::ArmSim& sim) const {
  const auto q = sim.q();
  std::vector<double> x(q.begin(), q.end());
  if (mode() == envs::ArmMode::kAcceleration) {
    const auto v = sim.qdot();
    x.insert(x.end(), v.begin(), v.end());
  }
  return x;
}

struct ArmTask::Rows {
  std::vector<double> x, y, u;
  std::vector<int64_t> episode, t;
  int64_t attempts = 0, successes = 0;
  datasets::Dataset dataset(int64_t nx) const {
    const auto n = static_cast<int64_t>(episode.size());
    auto tensor = [n](const std::vector<double>& v, int64_t cols) {
      return torch::from_blob(const_cast<double*>(v.data()), {n, cols}, torch::kFloat64).clone();
    };
    return datasets::make_dataset(tensor(x, nx), tensor(y, 6), tensor(u, envs::kArmJoints), episode, t);
  }
};

void ArmTask::demonstrate(int64_t first, int64_t count, int64_t total, uint64_t seed, const std::vector<double>& chol,
                          const std::string& label, std::ostream* log, Rows& rows) const {
  envs::ArmSim sim(c_.arm);
  const int64_t T = steps();
  for (int64_t d = first; d < first + count; ++d) {
    int64_t failures = 0;
    while (true) {
      auto rng = make_rng(seed, SeedPurpose::kDemonstration, {static_cast<uint64_t>(d), static_cast<uint64_t>(failures)});
      auto motor = make_rng(seed, SeedPurpose::kPlayerNoise, {static_cast<uint64_t>(d), static_cast<uint64_t>(failures)});
      auto injected = make_rng(seed, SeedPurpose::kFlightNoise, {static_cast<uint64_t>(d), static_cast<uint64_t>(failures)});
      const auto scene = draw_scene(1, rng);
      // This demonstration's style: speed, posture and (half the time) a via point.
      experts::ArmStyle style;
      style.speed = uniform_between(rng, 1 - c_.speed_spread, 1 + c_.speed_spread);
      const auto ready = experts::arm_ready_posture();
      for (size_t i = 0; i < style.posture.size(); ++i) style.posture[i] = ready[i] + uniform_between(rng, -c_.posture_spread, c_.posture_spread);
      style.has_via = uniform01(rng) < c_.via_probability;
      const Vec3 p0 = envs::panda_forward_kinematics(scene.start, c_.arm.tool).point[8];
      const Vec3 jitter = random_direction(rng);
      const double r = c_.via_radius * std::cbrt(uniform01(rng));
      for (size_t a = 0; a < 3; ++a) style.via[a] = 0.5 * (p0[a] + scene.goal[a]) + r * jitter[a];
      experts::ArmExpert expert(c_.expert, mode(), style, c_.arm.obstacle_radius, c_.arm.tool);
      sim.reset(scene.start, scene.goal, scene.obstacle);
      const size_t mark = rows.episode.size();
      for (int64_t k = 0; k < T; ++k) {
        const auto x = robot_state(sim);
        const auto u = expert.act_noisy(sim.q(), sim.qdot(), scene.goal, scene.obstacle,
                                        static_cast<double>(k) * c_.arm.period(), motor);
        rows.x.insert(rows.x.end(), x.begin(), x.end());
        rows.y.insert(rows.y.end(), scene.goal.begin(), scene.goal.end());
        rows.y.insert(rows.y.end(), scene.obstacle.begin(), scene.obstacle.end());
        rows.u.insert(rows.u.end(), u.begin(), u.end());
        rows.episode.push_back(d);
        rows.t.push_back(k);
        Joints executed = u;
        if (!chol.empty()) {
          double e[envs::kArmJoints];
          for (auto& v : e) v = standard_normal(injected);
          for (int i = 0; i < envs::kArmJoints; ++i)
            for (int j = 0; j <= i; ++j) executed[static_cast<size_t>(i)] += chol[static_cast<size_t>(7 * i + j)] * e[j];
        }
        sim.step(executed);
      }
      ++rows.attempts;
      const double miss = distance(sim.tool_point(), scene.goal);
      if (miss < c_.success_distance && !sim.touched_obstacle()) {
        ++rows.successes;
        break;
      }
      // a failed demonstration is dropped: the expert tries a new scene
      rows.x.resize(mark * static_cast<size_t>(nx()));
      rows.y.resize(mark * 6);
      rows.u.resize(mark * envs::kArmJoints);
      rows.episode.resize(mark);
      rows.t.resize(mark);
      if (++failures >= c_.max_failures_in_a_row)
        throw InputError(fmt::format("{}: the expert failed {} scenes in a row at demonstration {} (last: {:.3f} m "
                                     "from the goal{}); check the task's expert settings",
                                     label, failures, d + 1, miss, sim.touched_obstacle() ? ", touched the obstacle" : ""));
    }
    if (log && ((d + 1) % 10 == 0 || d + 1 == first + count))
      *log << fmt::format("[{}] demonstration {}/{}, expert success {}/{}\n", label, d + 1, total, rows.successes,
                          rows.attempts)
           << std::flush;
  }
}

datasets::Dataset ArmTask::collect(int64_t demos, uint64_t seed, std::ostream* log) const {
  if (demos <= 0) throw UsageError(fmt::format("{}: collect a positive number of demonstrations, got {}", name(), demos));
  Rows rows;
  demonstrate(0, demos, demos, seed, {}, "collect " + name(), log, rows);
  return rows.dataset(nx());
}

const RoundCollection* ArmTask::round_collection() const {
  return mode() == envs::ArmMode::kVelocity ? this : nullptr;
}

std::vector<int64_t> ArmTask::rounds_for(int64_t demos) const { return dart_rounds_for(default_demos(), demos); }

datasets::Dataset ArmTask::collect_rounds(const std::vector<int64_t>& rounds, uint64_t seed, const std::string& work_dir,
                                          int64_t learner_epochs, std::ostream* log) const {
  Rows rows;
  DartRounds dart;
  dart.collect = [&](int64_t first, int64_t count, const std::vector<double>& chol, const std::string& label) {
    demonstrate(first, count, rounds.back(), seed, chol, label, log, rows);
    return rows.dataset(nx());
  };
  dart.as_executed = [](torch::Tensor& pred) {
    const auto& limit = envs::PandaModel::qdot_max;
    const auto bound = torch::tensor(std::vector<double>(limit.begin(), limit.end()), torch::kFloat64);
    pred = torch::max(torch::min(pred, bound), -bound).contiguous();
  };
  return run_dart_rounds(*this, dart, rounds, seed, work_dir, learner_epochs, log);
}

training::TrainRunConfig ArmTask::train_defaults() const {
  training::TrainRunConfig c;
  c.task = name();
  const bool velocity = mode() == envs::ArmMode::kVelocity;
  c.model_based = !velocity;
  c.dynamics = velocity ? "single_integrator" : "double_integrator";
  // Not the reference's (it has no arm): 2 x 256 ReLU, the size of the scale
  // benchmark's policies, the inputs standardised from the data (joint angles
  // in rad, goal and obstacle in m), Adam 1e-3.
  c.hidden = {256, 256};
  c.activation = models::Activation::kReLU;
  c.normalization = training::InputNormalization::kData;
  c.val_fraction = 0.0;
  c.trainer.lr = 1e-3;
  // 500 epochs: the arm grid's budget (about 10 CPU-hours for its 350 runs).
  c.trainer.epochs = 500;
  c.trainer.batch_size = 0;  // rows / 10: ten steps an epoch, as every task of the paper
  // No ||A2|| term: y (goal, obstacle) holds still, so A = [[A1, A2], [0, 0]]
  // has the eigenvalues of A1 and zeros whatever A2 is, and the policy must
  // depend on the goal; the paper's term would only suppress the reach.
  c.trainer.loss.lambda_a2 = 0.0;
  c.trainer.loss.lambda_eig = velocity ? 10.0 : 1.0;
  // The mean over the batch, not the reference's sum: the batch grows 20-fold over
  // the demonstration counts and the sum's weight would grow with it.
  c.trainer.loss.eigen.reduction = loss::Reduction::kMean;
  c.trainer.loss.eigen.dt = c_.arm.period();
  c.trainer.log_every = 100;
  return c;
}

namespace {

struct Rollouts {
  std::vector<ArmOutcome> outcomes;
  std::vector<Drawn> drawn;
  std::unique_ptr<ArmFilm> film;  // eval --video: the first rollout's pictures
};

Rollouts roll(const ArmTask& task, const EvalOptions& o, const BatchController& control, const std::string& who) {
  const auto& c = task.config();
  const int64_t n = o.rollouts;
  std::vector<std::unique_ptr<envs::ArmSim>> sims;
  std::vector<ArmScene> scenes;
  for (int64_t k = 0; k < n; ++k) {
    auto rng = make_rng(o.seed, SeedPurpose::kRollout, {static_cast<uint64_t>(o.test_case), static_cast<uint64_t>(k)});
    scenes.push_back(task.draw_scene(o.test_case, rng));
    sims.push_back(std::make_unique<envs::ArmSim>(c.arm));
    sims.back()->reset(scenes.back().start, scenes.back().goal, scenes.back().obstacle);
  }
  Rollouts r;
  if (!o.video_path.empty() && n > 0) r.film = std::make_unique<ArmFilm>(task, o, *sims.front(), scenes.front(), who);
  const int64_t drawn = std::min(n, o.plotted);
  r.drawn.resize(static_cast<size_t>(drawn));
  const int64_t T = task.steps();
  const int64_t pose_every = std::max<int64_t>(1, std::llround(c.arm.control_hz));  // a pose a second
  std::vector<Joints> u(static_cast<size_t>(n));
  auto note = [&](int64_t step) {
    if (r.film) r.film->shoot(*sims.front(), step);
    for (int64_t k = 0; k < drawn; ++k) {
      auto& d = r.drawn[static_cast<size_t>(k)];
      d.path.push_back(sims[static_cast<size_t>(k)]->tool_point());
      if (step % pose_every == 0 || step == T) d.poses.push_back(envs::panda_forward_kinematics(sims[static_cast<size_t>(k)]->q(), c.arm.tool));
    }
  };
  for (int64_t step = 0; step < T; ++step) {
    note(step);
    control(sims, step, u);
    for (int64_t k = 0; k < n; ++k) {
      const auto& s = scenes[static_cast<size_t>(k)];
      if (s.push_step == step) sims[static_cast<size_t>(k)]->push(s.push_force, c.push_seconds);
      sims[static_cast<size_t>(k)]->step(u[static_cast<size_t>(k)]);
    }
  }
  note(T);
  for (int64_t k = 0; k < n; ++k) {
    const auto& sim = *sims[static_cast<size_t>(k)];
    ArmOutcome out;
    out.final_distance = distance(sim.tool_point(), sim.goal());
    out.least_clearance = sim.least_clearance();
    out.touched = sim.touched_obstacle();
    out.success = out.final_distance < c.success_distance && !out.touched;
    r.outcomes.push_back(out);
    if (k < drawn) {
      r.drawn[static_cast<size_t>(k)].scene = scenes[static_cast<size_t>(k)];
      r.drawn[static_cast<size_t>(k)].push_step = scenes[static_cast<size_t>(k)].push_step;
      r.drawn[static_cast<size_t>(k)].outcome = out;
    }
  }
  return r;
}

EvalResult score(const ArmTask& task, const EvalOptions& o, const Rollouts& r, const std::string& who) {
  EvalResult e;
  e.test_case = o.test_case;
  e.test_name = task.test_name(o.test_case);
  std::vector<double> distances, clearances;
  int64_t touched = 0, reached = 0;
  for (const auto& out : r.outcomes) {
    e.scores.push_back(out.success ? 1.0 : 0.0);
    distances.push_back(out.final_distance);
    clearances.push_back(out.least_clearance);
    touched += out.touched;
    reached += out.success;
  }
  e.mean = stats::mean(e.scores);
  e.sem = stats::sem(e.scores);
  const auto ci = stats::wilson_interval(reached, static_cast<int64_t>(r.outcomes.size()));
  e.details = {{"success_ci95_low", ci.low},
               {"success_ci95_high", ci.high},
               {"mean_final_distance_m", stats::mean(distances)},
               {"mean_least_clearance_m", stats::mean(clearances)},
               {"obstacle_touched", static_cast<double>(touched)}};
  if (r.film) {
    const auto& first = r.outcomes.front();
    r.film->finish(fmt::format("{}, {} test {} ({}), rollout 1 in MuJoCo's renderer: ends {:.1f} cm from its goal "
                               "(green), clearance {:.1f} cm; success {:.0f}% of {}",
                               who, task.name(), o.test_case, e.test_name, 100 * first.final_distance,
                               100 * first.least_clearance, 100 * e.mean, r.outcomes.size()));
  }
  if (!o.plot_path.empty() && !r.drawn.empty()) {
    const auto& first = r.drawn.front().outcome;
    write_rollouts_png(r.drawn, task.config().arm.obstacle_radius,
                       fmt::format("{}, {} test {} ({}): success {:.0f}%; rollout 1 ends {:.1f} cm from its goal, "
                                   "clearance {:.1f} cm{}",
                                   who, task.name(), o.test_case, e.test_name, 100 * e.mean, 100 * first.final_distance,
                                   100 * first.least_clearance, o.test_case == 3 ? " (x: the push)" : ""),
                       o.plot_path);
  }
  return e;
}

// Test-time action noise (--action-noise; the task's default is none):
// N(0, std^2) on every joint's command, one generator per rollout, the same
// for a policy and for the scripted expert.
class ActionNoise {
 public:
  explicit ActionNoise(const EvalOptions& o) {
    if (!std::isfinite(o.action_noise)) throw UsageError("--action-noise must be a finite number");
    std_ = std::max(0.0, o.action_noise);  // < 0: the task's, none
    for (int64_t k = 0; k < o.rollouts; ++k)
      rngs_.push_back(make_rng(o.seed, SeedPurpose::kTestActionNoise,
                               {static_cast<uint64_t>(o.test_case), static_cast<uint64_t>(k)}));
  }
  double draw(size_t rollout) { return std_ > 0 ? std_ * standard_normal(rngs_[rollout]) : 0.0; }

 private:
  double std_ = 0;
  std::vector<std::mt19937_64> rngs_;
};

}  // namespace

EvalResult ArmTask::evaluate(models::ExportedPolicy& policy, const EvalOptions& o) const {
  check_policy(policy);
  ActionNoise noise(o);
  auto state = torch::empty({o.rollouts, nx() + ny()}, torch::kFloat32);
  const auto control = [&](const std::vector<std::unique_ptr<envs::ArmSim>>& sims, int64_t, std::vector<Joints>& u) {
    torch::NoGradGuard no_grad;
    float* s = state.data_ptr<float>();
    const int64_t width = nx() + ny();
    for (size_t k = 0; k < sims.size(); ++k) {
      const auto x = robot_state(*sims[k]);
      float* row = s + static_cast<int64_t>(k) * width;
      for (size_t i = 0; i < x.size(); ++i) row[i] = static_cast<float>(x[i]);
      for (size_t a = 0; a < 3; ++a) row[nx() + static_cast<int64_t>(a)] = static_cast<float>(sims[k]->goal()[a]);
      for (size_t a = 0; a < 3; ++a) row[nx() + 3 + static_cast<int64_t>(a)] = static_cast<float>(sims[k]->obstacle()[a]);
    }
    const auto out = policy.forward(state).contiguous();
    const float* a = out.data_ptr<float>();
    for (size_t k = 0; k < sims.size(); ++k)
      for (size_t i = 0; i < envs::kArmJoints; ++i)
        u[k][i] = static_cast<double>(a[k * envs::kArmJoints + i]) + noise.draw(k);
  };
  // The figure's title names the algorithm (its label where it is a registered one).
  std::string who = policy.info().algorithm.empty() ? "policy" : policy.info().algorithm;
  for (const auto& a : algorithms::all_algorithms())
    if (a.name == who) who = a.label;
  who += " (" + policy.backend_name() + ")";
  return score(*this, o, roll(*this, o, control, who), who);
}

EvalResult ArmTask::evaluate_expert(const EvalOptions& o) const {
  experts::ArmStyle plain;
  plain.posture = experts::arm_ready_posture();
  const experts::ArmExpert expert(c_.expert, mode(), plain, c_.arm.obstacle_radius, c_.arm.tool);
  ActionNoise noise(o);
  const auto control = [&](const std::vector<std::unique_ptr<envs::ArmSim>>& sims, int64_t step, std::vector<Joints>& u) {
    for (size_t k = 0; k < sims.size(); ++k) {
      u[k] = expert.act(sims[k]->q(), sims[k]->qdot(), sims[k]->goal(), sims[k]->obstacle(),
                        static_cast<double>(step) * c_.arm.period());
      for (auto& joint : u[k]) joint += noise.draw(k);
    }
  };
  return score(*this, o, roll(*this, o, control, "expert"), "expert");
}

}  // namespace stablebc::tasks
