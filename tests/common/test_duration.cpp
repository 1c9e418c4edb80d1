// Progress durations, and the CPU clock that charges a job's data work to it
// without the time it spends waiting for another job's.
#include <gtest/gtest.h>

#include <time.h>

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

// The clock is the kernel's per-thread CPU clock: read between two of its
// own readings, the raw clock lies between them. The kernel's clock excludes
// sleep and other threads; these tests check that it is the one read, with no
// verdict that depends on how fast the CPU is.
TEST(Duration, ThreadCpuTimeIsTheThreadsClock) {
  const double before = thread_cpu_seconds();
  timespec t{};
  ASSERT_EQ(clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t), 0);
  const double after = thread_cpu_seconds();
  const double raw = static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  EXPECT_LE(before, raw);
  EXPECT_LE(raw, after);
}

TEST(Duration, ThreadCpuTimeIsTheCallingThreadsOnly) {
  // This thread works until its own clock has counted 50 ms, however long
  // that takes; a thread started afterwards has counted only its own start.
  volatile double sink = 0;
  while (thread_cpu_seconds() < 0.05) sink = sink + std::sqrt(sink + 1.0);
  double fresh = -1;
  std::thread other([&] { fresh = thread_cpu_seconds(); });
  other.join();
  EXPECT_GE(fresh, 0.0);
  EXPECT_LT(fresh, thread_cpu_seconds());
}

}  // namespace
}  // namespace stablebc
