// Progress durations, and the CPU clock that charges a job's data work to it
// without the time it spends waiting for another job's.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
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

TEST(Duration, ThreadCpuTimeCountsWorkNotWaiting) {
  const double before_wait = thread_cpu_seconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double waited = thread_cpu_seconds() - before_wait;
  EXPECT_GE(waited, 0.0);
  EXPECT_LT(waited, 0.1);  // asleep for 0.2 s of wall time: next to no CPU

  const double before_work = thread_cpu_seconds();
  volatile double sink = 0;
  for (int i = 0; i < 20000000; ++i) sink = sink + std::sqrt(static_cast<double>(i));
  EXPECT_GT(thread_cpu_seconds() - before_work, 0.0);
}

}  // namespace
}  // namespace stablebc
