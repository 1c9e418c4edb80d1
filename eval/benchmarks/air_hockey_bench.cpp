// The air-hockey frame pipeline, split so a slow part shows: the physics of
// one 20 Hz control period (50 MuJoCo steps), rendering one camera frame,
// tracking the puck in it, and the whole game step (all three).
#include <benchmark/benchmark.h>

#include "stablebc/envs/air_hockey_game.h"
#include "stablebc/vision/puck_tracker.h"

namespace {

using stablebc::envs::Vec2;

void air_hockey_physics_period(benchmark::State& state) {
  stablebc::envs::AirHockeyTable table;
  table.reset({1.0, 0.05}, {-1.2, 0.3}, {0.45, 0.0});
  int k = 0;
  for (auto _ : state) {
    table.step({0.2 * ((k++ % 20) < 10 ? 1 : -1), 0.1});
    if (table.puck()[0] < 0.3) table.place_puck({1.0, 0.05}, {-1.2, 0.3});
    benchmark::DoNotOptimize(table.puck());
  }
}

void air_hockey_render(benchmark::State& state) {
  stablebc::envs::AirHockeyCamera camera({}, {}, 1);
  double x = 0.5;
  for (auto _ : state) {
    x = x > 1.2 ? 0.5 : x + 0.01;
    benchmark::DoNotOptimize(camera.render({x, 0.05}, {0.5, 0.0}));
  }
}

void air_hockey_track(benchmark::State& state) {
  stablebc::envs::AirHockeyCamera camera({}, {}, 1);
  const cv::Mat frame = camera.render({0.9, 0.05}, {0.5, 0.0});
  for (auto _ : state) benchmark::DoNotOptimize(stablebc::vision::track_puck(frame));
}

void air_hockey_game_step(benchmark::State& state) {
  stablebc::envs::AirHockeyGameConfig config;
  stablebc::envs::AirHockeyGame game(config, 3);
  for (auto _ : state) {
    if (game.step({0.0, 0.1}).miss) game.relaunch(config.demo_launch);
    benchmark::DoNotOptimize(game.observation());
  }
}

}  // namespace

BENCHMARK(air_hockey_physics_period)->Unit(benchmark::kMicrosecond);
BENCHMARK(air_hockey_render)->Unit(benchmark::kMicrosecond);
BENCHMARK(air_hockey_track)->Unit(benchmark::kMicrosecond);
BENCHMARK(air_hockey_game_step)->Unit(benchmark::kMicrosecond);
