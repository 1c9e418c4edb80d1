#include "stablebc/tasks/air_hockey_task.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/plot/image_file.h"
#include "stablebc/plot/video_file.h"
#include "stablebc/stats/summary.h"

namespace stablebc::tasks {
namespace {


// Draws the first rollout's tracked puck path and paddle path over an empty table.
void write_paths_png(const envs::AirHockeyGameConfig& g, const std::vector<cv::Point2d>& puck,
                     const std::vector<cv::Point2d>& paddle, const std::string& title, const std::string& path) {
  envs::AirHockeyCameraConfig quiet = g.camera;
  quiet.noise_sigma = 0;
  envs::AirHockeyCamera camera(quiet, g.table, 0);
  cv::Mat table = camera.render({-1.0, 0.0}, {-1.0, 0.0});  // puck and paddle off the picture
  const int scale = 2, header = 28;
  cv::Mat big;
  cv::resize(table, big, cv::Size(), scale, scale, cv::INTER_LINEAR);
  cv::Mat img(big.rows + header, big.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  big.copyTo(img(cv::Rect(0, header, big.cols, big.rows)));
  auto to_img = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x * scale)), static_cast<int>(std::lround(p.y * scale)) + header);
  };
  auto polyline = [&](const std::vector<cv::Point2d>& pts, const cv::Scalar& colour) {
    for (size_t i = 1; i < pts.size(); ++i) cv::line(img, to_img(pts[i - 1]), to_img(pts[i]), colour, 2, cv::LINE_AA);
  };
  polyline(puck, cv::Scalar(60, 20, 220));
  polyline(paddle, cv::Scalar(140, 60, 0));
  cv::putText(img, title, cv::Point(6, 19), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  plot::write_png(img, path);
}

}  // namespace

double AirHockeyRollout::direction_changes_per_hit() const {
  return static_cast<double>(direction_changes) / std::max(hits, 1);
}

AirHockeyTask::AirHockeyTask(AirHockeyTaskConfig config)
    : Task([&] {
        TaskInfo i;
        i.name = "air_hockey";
        i.nx = 2, i.ny = 4, i.nu = 2;
        i.x_name = "paddle_position", i.y_name = "tracked_puck";
        i.algorithms = {"bc", "stable_bc", "stable_bc_no_a2", "stable_bc_discrete"};
        i.default_algorithms = {"bc", "stable_bc"};
        i.default_demos = {15, 60, 120, config.combined_seconds};
        i.data_unit = "seconds of data";
        i.tests = {{1, "hits, test launches", "consecutive hits (cap 25)", false},
                   {2, "direction changes, test launches", "direction changes per hit", true},
                   {3, "hits, demonstration launches", "consecutive hits (cap 25)", false}};
        i.default_rollouts = 10;
        i.has_camera = true;
        i.cost = {0, 4.4, 0.5, 1.6};
        return i;
      }()),
      c_(std::move(config)),
      players_(experts::air_hockey_players()) {}

datasets::Dataset AirHockeyTask::collect(int64_t demos, uint64_t seed, std::ostream* log) const {
  return record_subject(0, demos, seed, log);
}

std::vector<int64_t> AirHockeyTask::subjects_for(int64_t amount, int64_t rep) const {
  if (amount == c_.combined_seconds) {
    std::vector<int64_t> all(players_.size());
    for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int64_t>(k);
    return all;
  }
  return {rep % subjects()};
}

datasets::Dataset AirHockeyTask::record_subject(int64_t player, int64_t seconds, uint64_t seed,
                                                std::ostream* log) const {
  if (player < 0 || player >= subjects())
    throw UsageError(fmt::format("air_hockey has players 1..{}, got {}", subjects(), player + 1));
  if (seconds <= 0) throw UsageError(fmt::format("air_hockey: record a positive number of seconds, got {}", seconds));
  const double hz = c_.game.table.control_hz;
  const int64_t frames = static_cast<int64_t>(std::llround(static_cast<double>(seconds) * hz));
  envs::AirHockeyGame game(c_.game, derive_seed(seed, SeedPurpose::kSubjectGame, {static_cast<uint64_t>(player)}));
  experts::AirHockeyPlayer person(players_[static_cast<size_t>(player)], c_.game.table,
                                  derive_seed(seed, SeedPurpose::kSubjectPlayer, {static_cast<uint64_t>(player)}));
  auto x = torch::empty({frames, 2}, torch::kFloat64), y = torch::empty({frames, 4}, torch::kFloat64),
       u = torch::empty({frames, 2}, torch::kFloat64);
  double *xp = x.data_ptr<double>(), *yp = y.data_ptr<double>(), *up = u.data_ptr<double>();
  std::vector<int64_t> episode(static_cast<size_t>(frames)), t(static_cast<size_t>(frames));
  int64_t rally = 0, in_rally = 0, hits = 0, misses = 0;
  int longest = 0;
  const int64_t report_every = static_cast<int64_t>(30 * hz);
  for (int64_t f = 0; f < frames; ++f) {
    const auto obs = game.observation();
    const auto paddle = game.paddle();
    const auto command = person.act(paddle, game.table().puck());
    xp[2 * f] = paddle[0], xp[2 * f + 1] = paddle[1];
    for (int k = 0; k < 4; ++k) yp[4 * f + k] = obs[static_cast<size_t>(k)];
    up[2 * f] = command[0], up[2 * f + 1] = command[1];
    episode[static_cast<size_t>(f)] = rally;
    t[static_cast<size_t>(f)] = in_rally++;
    const auto step = game.step(command);
    hits += step.hit;
    longest = std::max(longest, game.hits());
    if (step.miss) {
      ++misses, ++rally, in_rally = 0;
      game.relaunch(c_.game.demo_launch);
      person.reset();
    }
    if (log && (f + 1) % report_every == 0)
      *log << fmt::format("[collect air_hockey] player {}: {:.0f}/{} s, {} hits, {} misses\n", player + 1,
                          static_cast<double>(f + 1) / hz, seconds, hits, misses)
           << std::flush;
  }
  if (log)
    *log << fmt::format("[collect air_hockey] player {}: {} rows, {} hits, {} misses: {:.2f} hits per miss, "
                        "longest rally {} hits; tracker lost the puck in {} frames\n",
                        player + 1, frames, hits, misses, static_cast<double>(hits) / std::max<int64_t>(misses, 1),
                        longest, game.lost_frames());
  return datasets::make_dataset(x, y, u, episode, t);
}

namespace {

// Rows `index` of `d` (time order kept by the caller), with episode ids shifted by `offset`.
datasets::Dataset rows_of(const datasets::Dataset& d, const std::vector<int64_t>& index, int64_t offset) {
  std::vector<int64_t> episode, t;
  for (int64_t i : index) {
    episode.push_back(d.episode[static_cast<size_t>(i)] + offset);
    t.push_back(d.t[static_cast<size_t>(i)]);
  }
  const auto idx = torch::tensor(index, torch::kInt64);
  return datasets::make_dataset(d.x.index_select(0, idx), d.y.index_select(0, idx), d.u.index_select(0, idx),
                                episode, t);
}

// The recordings one after the other, episode ids kept unique (rallies, not people, repeat).
datasets::Dataset pool(const std::vector<datasets::Dataset>& recordings) {
  datasets::Dataset pooled = recordings.front();
  for (size_t k = 1; k < recordings.size(); ++k) {
    const int64_t offset = *std::max_element(pooled.episode.begin(), pooled.episode.end()) + 1;
    std::vector<int64_t> all(static_cast<size_t>(recordings[k].size()));
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int64_t>(i);
    pooled = datasets::concat(pooled, rows_of(recordings[k], all, offset));
  }
  return pooled;
}

}  // namespace

datasets::Dataset AirHockeyTask::take_amount(const std::vector<datasets::Dataset>& recordings, int64_t amount,
                                             uint64_t seed, Draw draw, const std::string& source) const {
  const double hz = c_.game.table.control_hz;
  const int64_t rows = static_cast<int64_t>(std::llround(static_cast<double>(amount) * hz));
  if (amount <= 0) throw UsageError(fmt::format("--seconds must be positive, got {}", amount));
  if (recordings.empty()) throw InputError(source + ": no recordings to draw from");
  auto rng = make_rng(seed, SeedPurpose::kAmountDraw);
  auto shortfall = [&](int64_t asked, int64_t held) {
    return InputError(fmt::format("{}: {:g} s of data asked for ({} rows at {:.0f} Hz), but it holds {} rows "
                                  "({:.1f} s)",
                                  source, static_cast<double>(asked) / hz, asked, hz, held,
                                  static_cast<double>(held) / hz));
  };
  if (draw == Draw::kWithoutReplacement) {
    const auto pooled = pool(recordings);
    if (rows > pooled.size()) throw shortfall(rows, pooled.size());
    auto order = permutation(rng, pooled.size());
    order.resize(static_cast<size_t>(rows));
    std::sort(order.begin(), order.end());  // keep the rows in time order
    return rows_of(pooled, order, 0);
  }
  // With replacement, as the reference's random.choices: an equal share from
  // each recording (the combined set: k rows of each person), at most as many
  // rows as it holds so that "seconds of data" stays true.
  const auto n = static_cast<int64_t>(recordings.size());
  datasets::Dataset drawn;
  int64_t offset = 0;
  for (int64_t k = 0; k < n; ++k) {
    const auto& rec = recordings[static_cast<size_t>(k)];
    const int64_t share = rows / n + (k < rows % n ? 1 : 0);
    if (share > rec.size()) throw shortfall(share, rec.size());
    std::vector<int64_t> index(static_cast<size_t>(share));
    for (auto& i : index) i = static_cast<int64_t>(uniform_below(rng, static_cast<uint64_t>(rec.size())));
    std::sort(index.begin(), index.end());  // time order; a row drawn twice appears twice
    auto part = rows_of(rec, index, offset);
    if (rec.size() > 0) offset += *std::max_element(rec.episode.begin(), rec.episode.end()) + 1;
    drawn = drawn.size() > 0 ? datasets::concat(drawn, part) : part;
  }
  return drawn;
}

void AirHockeyTask::validate_data(const datasets::Dataset& data, const std::string& source) const {
  const auto& cam = c_.game.camera;
  const auto y = data.y.contiguous();
  const double* p = y.data_ptr<double>();
  for (int64_t r = 0; r < data.size(); ++r)
    for (int k = 0; k < 4; ++k) {
      const double v = p[4 * r + k], limit = k % 2 == 0 ? cam.width : cam.height;
      if (!(v >= -1.0 && v <= limit))
        throw InputError(fmt::format("{}: data row {} (episode {}), column y{}: puck pixel {} is outside the "
                                     "{}x{} camera image",
                                     source, r + 1, data.episode[static_cast<size_t>(r)], k, v, cam.width,
                                     cam.height));
    }
}

training::TrainRunConfig AirHockeyTask::train_defaults() const {
  training::TrainRunConfig c;
  c.task = name();
  c.dynamics = "single_integrator";  // the paddle integrates its velocity; the puck's g is unknown (model-free)
  // The reference's own air-hockey recipe (spec, air hockey, "Training"): 6-64-64-2 ReLU,
  // Adam 1e-4, 4000 epochs of 10 steps (batch = rows / 10), the eigenvalue term summed.
  // Until 0.3 this project used 128-128, Adam 1e-3, 1000 epochs and the mean
  // (reachable as --hidden 128,128 --lr 1e-3 --epochs 1000 --reduction mean).
  c.hidden = {64, 64};
  c.activation = models::Activation::kReLU;
  // The reference's normalisation, ((x0 - 0.55) * 6.5, x1 * 5, (p - c) / c), with this camera's centre c.
  const double cx = (c_.game.camera.width - 1) / 2.0, cy = (c_.game.camera.height - 1) / 2.0;
  c.input_mean = {0.55, 0.0, cx, cy, cx, cy};
  c.input_std = {1 / 6.5, 1 / 5.0, cx, cy, cx, cy};
  c.val_fraction = 0.0;
  c.trainer.lr = 1e-4;
  c.trainer.epochs = 4000;
  c.trainer.batch_size = 0;
  c.trainer.loss.lambda_a2 = 0.1;
  c.trainer.loss.lambda_eig = 10.0;
  c.trainer.loss.eigen.reduction = loss::Reduction::kSum;
  c.trainer.loss.eigen.dt = 1.0 / c_.game.table.control_hz;  // the discrete criterion's step: one frame
  c.trainer.log_every = 100;
  return c;
}

AirHockeyRollout AirHockeyTask::rollout(const Controller& controller, const envs::LaunchRange& launches,
                                        uint64_t seed, plot::AviFile* video, std::vector<cv::Point2d>* puck_path,
                                        std::vector<cv::Point2d>* paddle_path) const {
  envs::AirHockeyGame game(c_.game, seed);
  game.start(launches);
  AirHockeyRollout r;
  const double cos_limit = std::cos(c_.direction_change_deg * M_PI / 180.0);
  envs::Vec2 previous{0, 0};
  bool has_previous = false;
  while (true) {
    const auto paddle = game.paddle();
    const envs::Vec2 u = controller(game);
    const auto v = envs::command_velocity(c_.game.table, u);  // what the robot executes
    const double n = std::hypot(v[0], v[1]);
    if (n > 1e-3) {
      if (has_previous) {
        const double cosine = (v[0] * previous[0] + v[1] * previous[1]) / (n * std::hypot(previous[0], previous[1]));
        r.direction_changes += cosine < cos_limit;
      }
      previous = v, has_previous = true;
    }
    if (puck_path) puck_path->push_back(game.tracked_pixel());
    if (paddle_path) paddle_path->push_back(envs::to_pixel(c_.game.camera, paddle));
    const auto step = game.step(u);
    ++r.frames;
    if (video) {
      cv::Mat shown = game.frame().clone();
      cv::drawMarker(shown, cv::Point(static_cast<int>(std::lround(game.tracked_pixel().x)),
                                      static_cast<int>(std::lround(game.tracked_pixel().y))),
                     cv::Scalar(40, 200, 40), cv::MARKER_CROSS, 18, 2);
      cv::putText(shown, fmt::format("hits {}  t {:.1f} s", game.hits(), r.frames / c_.game.table.control_hz),
                  cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
      video->write(shown);
    }
    if (step.miss || game.hits() >= c_.game.max_hits) break;
  }
  r.hits = game.hits();
  return r;
}

namespace {

// The policy's command from the game's observation: x = paddle, y = tracked pixels.
AirHockeyTask::Controller policy_controller(models::ExportedPolicy& policy) {
  return [&policy, state = torch::zeros({1, 6}, torch::kFloat32)](const envs::AirHockeyGame& game) {
    torch::NoGradGuard no_grad;
    float* s = state.data_ptr<float>();
    const auto obs = game.observation();
    const auto paddle = game.paddle();
    s[0] = static_cast<float>(paddle[0]), s[1] = static_cast<float>(paddle[1]);
    for (int k = 0; k < 4; ++k) s[2 + k] = static_cast<float>(obs[static_cast<size_t>(k)]);
    const auto out = policy.forward(state).contiguous();
    const float* o = out.data_ptr<float>();
    return envs::Vec2{o[0], o[1]};
  };
}

}  // namespace

EvalResult AirHockeyTask::evaluate(models::ExportedPolicy& policy, const EvalOptions& o) const {
  check_policy(policy);
  return evaluate_with([&](int64_t) { return policy_controller(policy); }, o);
}

EvalResult AirHockeyTask::evaluate_subject(int64_t player, const EvalOptions& o) const {
  if (player < 0 || player >= subjects())
    throw UsageError(fmt::format("air_hockey has players 1..{}, got {}", subjects(), player + 1));
  return evaluate_with(
      [&](int64_t k) -> Controller {
        auto person = std::make_shared<experts::AirHockeyPlayer>(
            players_[static_cast<size_t>(player)], c_.game.table,
            derive_seed(o.seed, SeedPurpose::kSubjectRollout, {static_cast<uint64_t>(k)}));
        return [person](const envs::AirHockeyGame& game) { return person->act(game.paddle(), game.table().puck()); };
      },
      o);
}

EvalResult AirHockeyTask::evaluate_with(const std::function<Controller(int64_t)>& make, const EvalOptions& o) const {
  EvalResult r;
  r.test_case = o.test_case;
  r.test_name = test_name(o.test_case);
  std::unique_ptr<plot::AviFile> video;
  if (!o.video_path.empty())
    video = std::make_unique<plot::AviFile>(o.video_path, c_.game.table.control_hz, c_.game.camera.width,
                                            c_.game.camera.height);
  std::vector<double> hits, changes;
  int64_t at_cap = 0, frames = 0;
  std::vector<cv::Point2d> puck_path, paddle_path;
  for (int64_t k = 0; k < o.rollouts; ++k) {
    const bool first = k == 0;
    const auto& launches = o.test_case == 3 ? c_.game.demo_launch : c_.game.test_launch;
    const auto roll = rollout(make(k), launches, derive_seed(o.seed, SeedPurpose::kRollout, {static_cast<uint64_t>(k)}),
                              first ? video.get() : nullptr, first ? &puck_path : nullptr,
                              first ? &paddle_path : nullptr);
    hits.push_back(roll.hits);
    changes.push_back(roll.direction_changes_per_hit());
    at_cap += roll.hits >= c_.game.max_hits;
    frames += roll.frames;
  }
  if (video) video->commit();
  r.scores = o.test_case == 2 ? changes : hits;
  r.mean = stats::mean(r.scores);
  r.sem = stats::sem(r.scores);
  r.details = {{"mean_hits", stats::mean(hits)},
               {"mean_direction_changes_per_hit", stats::mean(changes)},
               {"rollouts_at_cap", static_cast<double>(at_cap)},
               {"mean_seconds_per_rollout", static_cast<double>(frames) / c_.game.table.control_hz /
                                                static_cast<double>(std::max<int64_t>(o.rollouts, 1))}};
  if (!o.plot_path.empty() && !puck_path.empty())
    write_paths_png(c_.game, puck_path, paddle_path,
                    fmt::format("rollout 1: {} hits; tracked puck (red), paddle (blue)", hits.front()),
                    o.plot_path);
  return r;
}

}  // namespace stablebc::tasks
