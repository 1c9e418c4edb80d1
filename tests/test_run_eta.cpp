// The grid's ETA: the estimates scaled by what the finished runs measured,
// and the data still to collect counted apart from the runs that share it.
#include <gtest/gtest.h>

#include "stablebc/experiments/run_eta.h"

namespace stablebc::experiments {
namespace {

TEST(RunEta, BeforeAnyRunTheEstimatesStandOverTheJobs) {
  RunEta eta(2);
  eta.planned("expert_rep0", 10);
  eta.planned("expert_rep0", 30);
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 20.0);
  EXPECT_EQ(eta.data_left(), 1u);
}

TEST(RunEta, TheFinishedRunsScaleTheEstimates) {
  RunEta eta(1);
  eta.data_present("d");
  for (int i = 0; i < 4; ++i) eta.planned("d", 10);
  eta.finished("d", 10, 20, 0.5);  // this machine takes twice the estimate
  EXPECT_EQ(eta.data_left(), 0u);
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 60.0);  // 3 runs x 10 estimated x 2
}

TEST(RunEta, SharedDataIsChargedOncePerItemNotToTheRuns) {
  // The quadrotor's shape: one expert pool per repetition, shared by three
  // algorithms; the first run of each repetition waits for its collection.
  RunEta eta(1);
  for (int rep = 0; rep < 3; ++rep)
    for (int alg = 0; alg < 3; ++alg) eta.planned("expert_rep" + std::to_string(rep), 5);
  eta.finished("expert_rep0", 5, 5, 200);  // collected: 200 s
  eta.finished("expert_rep0", 5, 5, 0.1);  // loaded what the first collected
  EXPECT_EQ(eta.data_left(), 2u);
  // 7 runs at the measured 1x of their estimate, and two more collections of 200 s.
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 7 * 5 + 2 * 200.0);
}

TEST(RunEta, DataAFinishedRunUsedIsNotCollectedAgain) {
  RunEta eta(2);
  eta.data_present("subjects_1_2");
  eta.planned("subjects_1_2", 8);
  eta.planned("subjects_3_4", 8);
  EXPECT_EQ(eta.data_left(), 1u);
  eta.finished("subjects_3_4", 8, 4, 30);
  EXPECT_EQ(eta.data_left(), 0u);
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 8 * 0.5 / 2);
}

}  // namespace
}  // namespace stablebc::experiments
