#include "stablebc/tasks/visual_task.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <cmath>
#include <filesystem>
#include <vector>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "stablebc/models/autoencoder.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/plot/gnuplot.h"
#include "stablebc/plot/image_file.h"
#include "stablebc/stats/summary.h"
#include "stablebc/training/autoencoder_report_file.h"

namespace stablebc::tasks {
namespace {

struct Rollout {
  std::vector<envs::Point> path;
  envs::Point goal;
};

std::string plot_rollouts(const envs::PointMassConfig& c, const std::vector<Rollout>& rollouts,
                          const std::string& title) {
  // Background: the goal images of the drawn rollouts, pixel (r, k) at (r - 10, k - 10).
  const int half = c.image_size / 2;
  std::vector<int> lit(static_cast<size_t>(c.image_size * c.image_size), 0);
  for (const auto& r : rollouts) {
    const cv::Mat img = envs::goal_image(c, r.goal);
    for (int i = 0; i < c.image_size; ++i)
      for (int k = 0; k < c.image_size; ++k)
        if (img.at<uint8_t>(i, k)) lit[static_cast<size_t>(i * c.image_size + k)] = 255;
  }
  std::string image;
  for (int i = 0; i < c.image_size; ++i) {
    for (int k = 0; k < c.image_size; ++k)
      image += fmt::format("{} {} {}\n", i - half, k - half, lit[static_cast<size_t>(i * c.image_size + k)]);
    image += "\n";
  }
  std::string paths, goals;
  for (const auto& r : rollouts) {
    for (const auto& p : r.path) paths += fmt::format("{} {}\n", p[0], p[1]);
    paths += "\n\n";
    goals += fmt::format("{} {}\n", r.goal[0], r.goal[1]);
  }
  std::string cmds = plot::datablock("img", image) + plot::datablock("paths", paths) + plot::datablock("goals", goals);
  cmds += fmt::format(
      "set title {}\nset size ratio -1\nset xrange [{}:{}]\nset yrange [{}:{}]\n"
      "set xlabel 'x_0 (image row - {})'\nset ylabel 'x_1 (image column - {})'\n"
      "set palette gray negative\nunset colorbox\nset key below\n"
      "plot $img using 1:2:3 with image notitle, \\\n"
      "     for [k=0:{}] $paths index k using 1:2 with linespoints pt 7 ps 0.5 lw 1.5 lc k+1 "
      "title (k==0 ? 'policy rollouts (30 steps)' : ''), \\\n"
      "     for [k=0:{}] $paths index k every ::0::0 using 1:2 with points pt 4 ps 1.5 lc k+1 "
      "title (k==0 ? 'start' : ''), \\\n"
      "     $goals using 1:2 with points pt 3 ps 2 lc rgb '#d62728' title 'true goal (black pixel: its image)'\n",
      plot::quoted(title), -half - 0.5, half + 0.5, -half - 0.5, half + 0.5, half, half,
      rollouts.size() - 1, rollouts.size() - 1);
  return cmds;
}

}  // namespace

VisualTask::VisualTask(VisualTaskConfig config)
    : Task([&] {
        TaskInfo i;
        i.name = "visual";
        i.nx = 2, i.ny = static_cast<int64_t>(config.env.image_size) * config.env.image_size, i.nu = 2;
        i.x_name = "point_position", i.y_name = "goal_image";
        i.algorithms = {"bc", "stable_bc", "stable_bc_discrete"};
        i.default_demos = {100, 250, 500, 1000};
        i.data_unit = "data points";
        i.tests = {{1, "random start and goal", "final state error", true}};
        // Point i is drawn from the seed of (seed, i).
        i.nested_demos = true;
        i.trains_encoder = true;
        i.cost = {45, 0.04, 1, 1.5};
        return i;
      }()),
      c_(std::move(config)) {}

datasets::Dataset VisualTask::collect(int64_t demos, uint64_t seed, std::ostream* log) const {
  const int64_t np = ny();
  auto x = torch::empty({demos, 2}, torch::kFloat64), y = torch::empty({demos, np}, torch::kFloat64),
       u = torch::empty({demos, 2}, torch::kFloat64);
  double *xp = x.data_ptr<double>(), *yp = y.data_ptr<double>(), *up = u.data_ptr<double>();
  std::vector<int64_t> episode(static_cast<size_t>(demos)), t(static_cast<size_t>(demos), 0);
  for (int64_t i = 0; i < demos; ++i) {
    auto rng = make_rng(seed, SeedPurpose::kDemonstration, {static_cast<uint64_t>(i)});
    const auto start = envs::sample_point(c_.env, rng), goal = envs::sample_point(c_.env, rng);
    envs::image_pixels(envs::goal_image(c_.env, goal), yp + i * np);
    const auto a = envs::expert_action(c_.env, start, goal);
    xp[2 * i] = start[0], xp[2 * i + 1] = start[1];
    up[2 * i] = a[0], up[2 * i + 1] = a[1];
    episode[static_cast<size_t>(i)] = i;
  }
  if (log) *log << fmt::format("[collect visual] {} points with 21x21 goal images\n", demos);
  return datasets::make_dataset(x, y, u, episode, t);
}

training::TrainRunConfig VisualTask::train_defaults() const {
  training::TrainRunConfig c;
  c.task = name();
  c.dynamics = "single_integrator";  // x(t+1) = x(t) + u: df/dx = 0, df/du = I
  // The reference: input (x / 10, z), 12-64-64-2 ReLU, Adam 1e-4, 4000 epochs, batch N/10.
  c.hidden = {64, 64};
  c.activation = models::Activation::kReLU;
  const int64_t latent = models::AutoencoderOptions().latent();
  c.input_mean.assign(static_cast<size_t>(2 + latent), 0.0);
  c.input_std.assign(static_cast<size_t>(2 + latent), 1.0);
  c.input_std[0] = c.input_std[1] = c_.env.bound;
  c.val_fraction = 0.0;
  c.trainer.lr = 1e-4;
  c.trainer.epochs = 4000;
  c.trainer.batch_size = 0;
  c.trainer.loss.lambda_a2 = 0.1;
  c.trainer.loss.lambda_eig = 10.0;
  c.trainer.log_every = 500;
  return c;
}

void VisualTask::validate_data(const datasets::Dataset& data, const std::string& source) const {
  const auto y = data.y.contiguous();
  const double* p = y.data_ptr<double>();
  const int64_t np = data.ny();
  for (int64_t r = 0; r < data.size(); ++r)
    for (int64_t k = 0; k < np; ++k) {
      const double v = p[r * np + k];
      if (!(v >= 0.0 && v <= 255.0))
        throw InputError(fmt::format("{}: data row {} (episode {}), column y{}: pixel value {} is outside 0..255",
                                     source, r + 1, data.episode[static_cast<size_t>(r)], k, v));
    }
}

bool VisualTask::prepared(const std::string& work_dir) const {
  std::error_code ec;  // one that cannot be looked at is not there
  return std::filesystem::exists(work_dir + "/autoencoder.pt", ec);
}

void VisualTask::prepare(training::TrainRunConfig& config, const datasets::Dataset& demos,
                         const std::string& work_dir, std::ostream* log) const {
  // The user's: run_training loads it and checks that it takes the data's pixels.
  if (!config.encoder_path.empty()) return;
  const std::string path = work_dir + "/autoencoder.pt";
  config.encoder_path = path;
  if (prepared(work_dir)) {
    if (log) *log << "[autoencoder] reusing " << path << "\n";
    return;
  }
  auto options = c_.autoencoder;
  options.seed = derive_seed(config.seed, SeedPurpose::kAutoencoder);
  if (!log) options.log_every = 0;
  auto ae = training::train_autoencoder(demos.y, options, log);
  ensure_directory(work_dir);
  // The report: training images and fresh test images.
  const auto test = collect(c_.autoencoder_test_images, derive_seed(config.seed, SeedPurpose::kAutoencoderTest), nullptr);
  const auto on_train = training::evaluate_autoencoder(ae, demos.y);
  const auto on_test = training::evaluate_autoencoder(ae, test.y);
  training::write_autoencoder_report_file(
      work_dir + "/" + training::kAutoencoderReportFile,
      {options.epochs, on_train.images, on_test.images, on_train.mse, on_test.mse, on_train.goal_pixel_hit,
       on_test.goal_pixel_hit});
  models::save_autoencoder(ae, path);  // last: its presence means "done"
  if (log)
    *log << fmt::format("[autoencoder] reconstruction mse {:.4g} (train) / {:.4g} (test, {} fresh images); "
                        "decoded brightest pixel = goal pixel in {:.1f}% / {:.1f}%; saved {}\n",
                        on_train.mse, on_test.mse, on_test.images, 100 * on_train.goal_pixel_hit,
                        100 * on_test.goal_pixel_hit, path);
}

EvalResult VisualTask::evaluate(models::ExportedPolicy& policy, const EvalOptions& o) const {
  check_policy(policy);
  EvalResult r;
  r.test_case = o.test_case;
  r.test_name = test_name(o.test_case);
  const int64_t n = o.rollouts, np = ny();
  auto state = torch::zeros({n, 2 + np}, torch::kFloat32);
  float* s = state.data_ptr<float>();
  std::vector<envs::Point> x(static_cast<size_t>(n)), goal(static_cast<size_t>(n));
  std::vector<double> pixels(static_cast<size_t>(np));
  std::vector<Rollout> drawn;
  for (int64_t k = 0; k < n; ++k) {
    auto rng = make_rng(o.seed, SeedPurpose::kRollout, {static_cast<uint64_t>(k)});
    x[k] = envs::sample_point(c_.env, rng);
    goal[k] = envs::sample_point(c_.env, rng);
    envs::image_pixels(envs::goal_image(c_.env, goal[k]), pixels.data());
    for (int64_t j = 0; j < np; ++j) s[k * (2 + np) + 2 + j] = static_cast<float>(pixels[j]);
    if (!o.plot_path.empty() && k < o.plotted) drawn.push_back({{x[k]}, goal[k]});
  }
  torch::NoGradGuard no_grad;
  for (int64_t step = 0; step < c_.env.steps; ++step) {
    for (int64_t k = 0; k < n; ++k) {
      s[k * (2 + np)] = static_cast<float>(x[k][0]);
      s[k * (2 + np) + 1] = static_cast<float>(x[k][1]);
    }
    const auto u = policy.forward(state).contiguous();
    const float* up = u.data_ptr<float>();
    for (int64_t k = 0; k < n; ++k) {
      const auto step_u = envs::clip_step(c_.env, {up[2 * k], up[2 * k + 1]});
      x[k] = {x[k][0] + step_u[0], x[k][1] + step_u[1]};
      if (k < static_cast<int64_t>(drawn.size())) drawn[k].path.push_back(x[k]);
    }
  }
  for (int64_t k = 0; k < n; ++k) r.scores.push_back(std::hypot(x[k][0] - goal[k][0], x[k][1] - goal[k][1]));
  r.mean = stats::mean(r.scores);
  r.sem = stats::sem(r.scores);
  int64_t within_one = 0;
  for (double v : r.scores) within_one += v <= 1.0;
  r.details = {{"fraction_within_1", static_cast<double>(within_one) / static_cast<double>(n)}};
  if (!o.plot_path.empty())
    plot::render_png(o.plot_path,
                     plot_rollouts(c_.env, drawn,
                                   fmt::format("visual point mass: {} of {} rollouts, mean final error {:.2f}",
                                               drawn.size(), n, r.mean)),
                     900, 720);
  return r;
}

void VisualTask::write_preview(const datasets::Dataset& data, const std::string& png_path, int count) const {
  const int size = c_.env.image_size, scale = 8, cols = 6, label_h = 22;
  const int shown = static_cast<int>(std::min<int64_t>(count, data.size()));
  if (shown == 0) throw InputError(png_path + ": no images to draw");
  const int rows = (shown + cols - 1) / cols, cell_w = size * scale + 8, cell_h = size * scale + label_h + 8;
  cv::Mat sheet(rows * cell_h, cols * cell_w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto y = data.y.contiguous();
  const auto x = data.x.contiguous();
  const double *yp = y.data_ptr<double>(), *xp = x.data_ptr<double>();
  for (int i = 0; i < shown; ++i) {
    cv::Mat img(size, size, CV_8UC1);
    for (int r = 0; r < size; ++r)
      for (int k = 0; k < size; ++k)
        img.at<uint8_t>(r, k) = static_cast<uint8_t>(std::lround(yp[i * size * size + r * size + k]));
    cv::Mat big, color;
    cv::resize(img, big, cv::Size(size * scale, size * scale), 0, 0, cv::INTER_NEAREST);
    cv::cvtColor(big, color, cv::COLOR_GRAY2BGR);
    const int ox = (i % cols) * cell_w + 4, oy = (i / cols) * cell_h + 4;
    color.copyTo(sheet(cv::Rect(ox, oy, size * scale, size * scale)));
    cv::Point brightest;
    cv::minMaxLoc(img, nullptr, nullptr, nullptr, &brightest);  // (col, row)
    const std::string label = fmt::format("goal {},{} | at {},{}", brightest.y - size / 2, brightest.x - size / 2,
                                          std::lround(xp[2 * i]), std::lround(xp[2 * i + 1]));
    cv::putText(sheet, label, cv::Point(ox, oy + size * scale + 15), cv::FONT_HERSHEY_PLAIN, 0.85,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  plot::write_png(sheet, png_path);
}

}  // namespace stablebc::tasks
