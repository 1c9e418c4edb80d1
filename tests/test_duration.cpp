// Progress durations, and the CPU clock that charges a job's data work to it
// without the time it spends waiting for another job's.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <thread>

#include "stablebc/common/duration.h"

namespace stablebc {
namespace {

TEST(Duration, FormatsSecondsMinutesHours) {
  EXPECT_EQ(format_duration(-3), "0s");
  EXPECT_EQ(format_duration(42.4), "42s");
  EXPECT_EQ(format_duration(187), "3m07s");
  EXPECT_EQ(format_duration(3900), "1h05m");
}

TEST(Duration, ThreadCpuTimeDoesNotCountSleep) {
  const double before_wait = thread_cpu_seconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double waited = thread_cpu_seconds() - before_wait;
  EXPECT_GE(waited, 0.0);
  EXPECT_LT(waited, 0.1);  // asleep for 0.2 s of wall time: next to no CPU
}

double busy(int64_t steps) {
  const double start = thread_cpu_seconds();
  volatile double sink = 0;
  for (int64_t i = 0; i < steps; ++i) sink = sink + std::sqrt(sink + 1.0);
  return thread_cpu_seconds() - start;
}

TEST(Duration, ThreadCpuTimeIsTheCallingThreadsOnly) {
  // Another thread's work while this one waits for it (a job waiting for
  // the data another job makes) is the other's.
  double worker = 0;
  const double before = thread_cpu_seconds();
  std::thread other([&] { worker = busy(50'000'000); });
  other.join();
  const double waiter = thread_cpu_seconds() - before;
  EXPECT_GT(worker, 0.0);
  EXPECT_LT(waiter, 0.25 * worker);  // joining costs next to nothing
}

}  // namespace
}  // namespace stablebc
