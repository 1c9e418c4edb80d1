// A learned policy in a robot's control loop, as a real-time controller runs
// one (the pattern of ros2_control's learned-controller demos): a fast servo
// loop (here 1 kHz) that must never miss its tick, and the policy evaluated
// at its own, slower rate inside it (here 10 Hz, the rate of its training
// data), the command interpolated between inferences. Nothing but the
// LibTorch-free runtime (stablebc::runtime) and Eigen: no allocation and no
// lock after start-up, ticks on absolute clock_nanosleep deadlines.
//
//   deploy_policy POLICY.sbcw [--ticks N] [--rate-hz R] [--policy-hz P]
//                 [--fifo] [--mlock] [--cpu K] [--spin-us W] [--seed S] [--json FILE]
//
// POLICY.sbcw: `stablebc export policy.pt --out policy.sbcw`. The plant is a
// mobile base (x_dot = u, speed saturated at 1 m/s: the robot of
// ../train_own_data; the intersection task's car has the same shape), a new
// start and goal every 5 s of robot time. --fifo: SCHED_FIFO priority 80;
// --mlock: mlockall; --cpu: pin to core K; --spin-us: sleep until W us before
// each deadline and spin from there (a wake-up from sleep costs tens of us on
// a virtual machine); the timer slack is always 1 ns. It reports the inference's
// latency, the ticks' lateness (wake-up after the deadline), late ticks (work
// that ended after the next tick's deadline), missed deadlines (every
// deadline such a tick overran; the loop skips them rather than bursting) and
// the plant's distance to its goals.
#include <errno.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <stablebc/runtime/policy_runtime.h>

namespace {

constexpr double kMaxSpeed = 1.0;     // the base saturates its command [m/s]
constexpr double kEpisodeSeconds = 5.0;
constexpr int kMaxWarnings = 10;      // overrun warnings printed, then only counted

int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return int64_t{t.tv_sec} * 1000000000 + t.tv_nsec;
}

// Sleeps until `spin_ns` before `deadline`, then spins up to it.
void sleep_until_ns(int64_t deadline, int64_t spin_ns) {
  const int64_t wake = deadline - spin_ns;
  timespec t{};
  t.tv_sec = wake / 1000000000;
  t.tv_nsec = wake % 1000000000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
  while (spin_ns > 0 && now_ns() < deadline) {
  }
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

struct Options {
  std::string policy, json;
  long ticks = 20000;
  double rate_hz = 1000, policy_hz = 10, spin_us = 0;
  bool fifo = false, mlock = false;
  int cpu = -1;
  unsigned seed = 1;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "deploy_policy: %s\nusage: deploy_policy POLICY.sbcw [--ticks N] [--rate-hz R] [--policy-hz P] "
               "[--fifo] [--mlock] [--cpu K] [--spin-us W] [--seed S] [--json FILE]\n",
               why.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  if (argc < 2 || argv[1][0] == '-') usage("the first argument is the policy (a .sbcw file)");
  o.policy = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--fifo") { o.fifo = true; continue; }
    if (flag == "--mlock") { o.mlock = true; continue; }
    if (i + 1 >= argc) usage(flag + " needs a value");
    const std::string value = argv[++i];
    try {
      size_t used = 0;
      if (flag == "--ticks") o.ticks = std::stol(value, &used);
      else if (flag == "--rate-hz") o.rate_hz = std::stod(value, &used);
      else if (flag == "--policy-hz") o.policy_hz = std::stod(value, &used);
      else if (flag == "--cpu") o.cpu = std::stoi(value, &used);
      else if (flag == "--spin-us") o.spin_us = std::stod(value, &used);
      else if (flag == "--seed") o.seed = static_cast<unsigned>(std::stoul(value, &used));
      else if (flag == "--json") o.json = value, used = value.size();
      else usage("unknown option " + flag);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::logic_error&) {
      usage("bad value for " + flag + ": " + value);
    }
  }
  if (o.ticks < 1) usage("--ticks must be at least 1");
  if (!(o.rate_hz >= 1 && o.rate_hz <= 100000)) usage("--rate-hz must be in [1, 100000]");
  if (!(o.policy_hz > 0 && o.policy_hz <= o.rate_hz)) usage("--policy-hz must be in (0, --rate-hz]");
  if (!(o.spin_us >= 0 && o.spin_us < 1e6 / o.rate_hz)) usage("--spin-us must be in [0, the period)");
  const double ratio = o.rate_hz / o.policy_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) usage("--rate-hz must be a whole multiple of --policy-hz");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::unique_ptr<stablebc::runtime::PolicyRuntime<double>> policy;
  try {
    policy = std::make_unique<stablebc::runtime::PolicyRuntime<double>>(o.policy);
  } catch (const stablebc::runtime::LoadError& e) {
    std::fprintf(stderr, "deploy_policy: %s\n", e.what());
    return 1;
  }
  if (policy->nx() != 2 || policy->ny() != 2 || policy->nu() != 2) {
    std::fprintf(stderr,
                 "deploy_policy: %s has nx=%lld, ny=%lld, nu=%lld; this plant needs 2, 2, 2 (position, goal -> "
                 "velocity)\n",
                 o.policy.c_str(), static_cast<long long>(policy->nx()), static_cast<long long>(policy->ny()),
                 static_cast<long long>(policy->nu()));
    return 1;
  }

  // Real-time set-up, before the first deadline: timer slack, pin, lock memory, schedule.
  // A SCHED_OTHER thread's sleeps may end up to 50 us late by default (the
  // kernel's timer slack, which groups wake-ups); 1 ns asks for none.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      std::fprintf(stderr, "deploy_policy: cannot pin to core %d: %s\n", o.cpu, std::strerror(errno));
      return 1;
    }
  }
  const long period_ticks = std::lround(o.rate_hz / o.policy_hz);
  std::vector<double> infer_us, late_us;  // sized now: the loop only writes into them
  infer_us.reserve(static_cast<size_t>(o.ticks / period_ticks + 1));
  late_us.assign(static_cast<size_t>(o.ticks), 0.0);
  if (o.mlock && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "deploy_policy: mlockall refused (%s): raise the memlock limit (ulimit -l)\n",
                 std::strerror(errno));
    return 1;
  }
  if (o.fifo) {
    sched_param p{};
    p.sched_priority = 80;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      std::fprintf(stderr,
                   "deploy_policy: SCHED_FIFO refused (%s): run as root or grant rtprio (limits.conf, "
                   "CAP_SYS_NICE)\n",
                   std::strerror(errno));
      return 1;
    }
  }

  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> where(-1.0, 1.0);
  double state[4] = {0, 0, 0, 0};  // position, goal: the policy's input
  double target[2] = {0, 0}, previous[2] = {0, 0};  // the latest and the previous inference
  for (int k = 0; k < 1000; ++k) policy->act(state, target);  // caches warm before the first deadline

  const int64_t period_ns = std::llround(1e9 / o.rate_hz);
  const int64_t spin_ns = std::llround(1e3 * o.spin_us);
  const double dt = 1.0 / o.rate_hz;
  const long episode_ticks = std::lround(kEpisodeSeconds * o.rate_hz);
  std::vector<double> final_distance;
  final_distance.reserve(static_cast<size_t>(o.ticks / episode_ticks + 2));
  long late = 0, missed = 0, overruns = 0, warnings = 0;
  const int64_t start = now_ns() + 10 * period_ns;
  int64_t deadline = start;
  for (long k = 0; k < o.ticks; ++k) {
    sleep_until_ns(deadline, spin_ns);
    const int64_t woke = now_ns();
    late_us[static_cast<size_t>(k)] = 1e-3 * static_cast<double>(woke - deadline);

    if (k % episode_ticks == 0) {
      if (k > 0) final_distance.push_back(std::hypot(state[2] - state[0], state[3] - state[1]));
      for (double& v : state) v = where(rng);
      previous[0] = previous[1] = target[0] = target[1] = 0;
    }
    if (k % period_ticks == 0) {  // the policy's tick: a new target command
      previous[0] = target[0], previous[1] = target[1];
      const int64_t t0 = now_ns();
      policy->act(state, target);
      const int64_t t1 = now_ns();
      infer_us.push_back(1e-3 * static_cast<double>(t1 - t0));
      if (t1 - t0 > period_ns * period_ticks) {
        ++overruns;
        if (warnings++ < kMaxWarnings)
          std::fprintf(stderr, "deploy_policy: warning: inference at tick %ld took %.1f us, over its %.1f us period\n",
                       k, 1e-3 * static_cast<double>(t1 - t0), 1e-3 * static_cast<double>(period_ns * period_ticks));
      }
    }
    // Linear interpolation from the previous inference to the latest over one
    // policy period (a smooth command for the servo, one policy period behind).
    const double s = static_cast<double>(k % period_ticks + 1) / static_cast<double>(period_ticks);
    double u[2] = {previous[0] + s * (target[0] - previous[0]), previous[1] + s * (target[1] - previous[1])};
    const double speed = std::hypot(u[0], u[1]);
    const double scale = speed > kMaxSpeed ? kMaxSpeed / speed : 1.0;
    state[0] += dt * scale * u[0];
    state[1] += dt * scale * u[1];

    deadline += period_ns;
    const int64_t done = now_ns();
    if (done > deadline) {  // this tick's work ended after the next deadline: a late tick
      ++late;
      // Every deadline it overran is missed; skip them (do not burst).
      while (deadline < done) {
        deadline += period_ns;
        ++missed;
      }
    }
  }
  final_distance.push_back(std::hypot(state[2] - state[0], state[3] - state[1]));
  const double elapsed_s = 1e-9 * static_cast<double>(now_ns() - start);

  double mean_distance = 0;
  for (double d : final_distance) mean_distance += d / static_cast<double>(final_distance.size());
  const char* sched = o.fifo ? "SCHED_FIFO 80" : "SCHED_OTHER";
  std::printf("%s: %ld ticks at %.0f Hz (%.1f s), policy at %.0f Hz, %s%s%s%s\n", o.policy.c_str(), o.ticks,
              o.rate_hz, elapsed_s, o.policy_hz, sched, o.mlock ? ", mlockall" : "",
              o.cpu >= 0 ? (", core " + std::to_string(o.cpu)).c_str() : "",
              o.spin_us > 0 ? (", spin " + std::to_string(static_cast<long>(o.spin_us)) + " us").c_str() : "");
  std::printf("inference: %zu calls, median %.2f us, p99 %.2f us, p99.9 %.2f us, max %.2f us; %ld overruns\n",
              infer_us.size(), percentile(infer_us, 0.5), percentile(infer_us, 0.99), percentile(infer_us, 0.999),
              *std::max_element(infer_us.begin(), infer_us.end()), overruns);
  const double worst_late = *std::max_element(late_us.begin(), late_us.end());
  std::printf("ticks: lateness median %.1f us, p99 %.1f us, p99.9 %.1f us, worst %.1f us; %ld late ticks, %ld missed "
              "deadlines\n",
              percentile(late_us, 0.5), percentile(late_us, 0.99), percentile(late_us, 0.999), worst_late, late, missed);
  std::printf("plant: %zu episodes, mean distance to goal after %.0f s %.3f m\n", final_distance.size(),
              kEpisodeSeconds, mean_distance);
  if (!o.json.empty()) {
    const std::string tmp = o.json + ".tmp";
    FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "deploy_policy: cannot write %s: %s\n", tmp.c_str(), std::strerror(errno));
      return 1;
    }
    std::fprintf(f,
                 "{\"policy\": \"%s\", \"ticks\": %ld, \"rate_hz\": %.17g, \"policy_hz\": %.17g, \"sched\": \"%s\", "
                 "\"mlockall\": %s, \"cpu\": %d, \"spin_us\": %.17g, \"elapsed_s\": %.6f,\n"
                 " \"inference_us\": {\"calls\": %zu, \"p50\": %.4f, \"p99\": %.4f, \"p999\": %.4f, \"max\": %.4f},\n"
                 " \"lateness_us\": {\"p50\": %.3f, \"p99\": %.3f, \"p999\": %.3f, \"max\": %.3f},\n"
                 " \"late_ticks\": %ld, \"missed_deadlines\": %ld, \"overruns\": %ld, \"mean_final_distance_m\": %.6f}\n",
                 o.policy.c_str(), o.ticks, o.rate_hz, o.policy_hz, sched, o.mlock ? "true" : "false", o.cpu,
                 o.spin_us, elapsed_s, infer_us.size(), percentile(infer_us, 0.5), percentile(infer_us, 0.99),
                 percentile(infer_us, 0.999), *std::max_element(infer_us.begin(), infer_us.end()),
                 percentile(late_us, 0.5), percentile(late_us, 0.99), percentile(late_us, 0.999), worst_late, late,
                 missed, overruns, mean_distance);
    if (std::fclose(f) != 0 || std::rename(tmp.c_str(), o.json.c_str()) != 0) {
      std::fprintf(stderr, "deploy_policy: cannot write %s: %s\n", o.json.c_str(), std::strerror(errno));
      return 1;
    }
  }
  return 0;
}
