#pragma once
/// \file
/// Durations for progress lines: "42s", "3m07s", "1h05m", the time since a
/// start, and a thread's CPU time.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

#include <time.h>

namespace stablebc {

inline std::string format_duration(double seconds) {
  const auto s = static_cast<int64_t>(std::llround(seconds < 0 ? 0 : seconds));
  auto two = [](int64_t v) { return (v < 10 ? "0" : "") + std::to_string(v); };
  if (s < 60) return std::to_string(s) + "s";
  if (s < 3600) return std::to_string(s / 60) + "m" + two(s % 60) + "s";
  return std::to_string(s / 3600) + "h" + two((s / 60) % 60) + "m";
}

/// Wall seconds since `start` (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// CPU seconds the calling thread has used: unlike wall time, it does not
/// count waiting (for a lock another job holds while it collects data), nor
/// the work of other threads (so it is a job's whole cost only while the job
/// runs on its one thread). 0 if the clock cannot be read.
inline double thread_cpu_seconds() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0.0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace stablebc
