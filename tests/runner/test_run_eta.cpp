// The grid's ETA: the estimates scaled by what the finished runs measured,
// and the data still to make counted apart from the runs that share it.
#include <gtest/gtest.h>

#include <string>

#include "stablebc/runner/run_eta.h"

namespace stablebc::experiments {
namespace {

constexpr double kTol = 1e-9;

TEST(RunEta, BeforeAnyRunTheEstimatesStandOverTheJobs) {
  RunEta eta(2);
  eta.planned("expert_rep0", 10);
  eta.planned("expert_rep0", 30);
  EXPECT_NEAR(eta.seconds_left(), 20.0, kTol);
  EXPECT_EQ(eta.data_left(), 1u);
}

TEST(RunEta, TheFinishedRunsScaleTheEstimates) {
  RunEta eta(1);
  eta.data_present("d");
  for (int i = 0; i < 4; ++i) eta.planned("d", 10);
  eta.finished("d", 10, 20, 0.5);  // this machine takes twice the estimate
  EXPECT_EQ(eta.data_left(), 0u);
  EXPECT_NEAR(eta.seconds_left(), 60.0, kTol);  // 3 runs x 10 estimated x 2
}

TEST(RunEta, SharedDataIsChargedOncePerItemNotToTheRuns) {
  // The quadrotor's shape: one expert pool per repetition, shared by three
  // algorithms; the first run of each repetition makes it.
  RunEta eta(1);
  for (int rep = 0; rep < 3; ++rep)
    for (int alg = 0; alg < 3; ++alg) eta.planned("expert_rep" + std::to_string(rep), 5);
  eta.finished("expert_rep0", 5, 5, 200);  // made it: 200 s
  eta.finished("expert_rep0", 5, 5, 0.1);  // loaded what the first made
  EXPECT_EQ(eta.data_left(), 2u);
  // 7 runs at the measured 1x of their estimate, and two more items of 200 s.
  EXPECT_NEAR(eta.seconds_left(), 7 * 5 + 2 * 200.0, kTol);
}

TEST(RunEta, ARunThatOnlyLoadedMayFinishFirst) {
  // The run that waited for the item and trained faster reports ~0 for it;
  // the item keeps the cost of the run that made it.
  RunEta eta(1);
  for (int rep = 0; rep < 2; ++rep)
    for (int alg = 0; alg < 2; ++alg) eta.planned("expert_rep" + std::to_string(rep), 5);
  eta.finished("expert_rep0", 5, 5, 0.05);
  eta.finished("expert_rep0", 5, 5, 150);
  EXPECT_NEAR(eta.seconds_left(), 2 * 5 + 150.0, kTol);
}

TEST(RunEta, ItemsFoundOnDiskDoNotLowerTheCostOfThoseStillToMake) {
  // A resumed grid: rep 0's pool was made by an earlier process (loaded in
  // 0.2 s), rep 1's made now (180 s); rep 2's still to make.
  RunEta eta(1);
  for (int rep = 0; rep < 3; ++rep) eta.planned("expert_rep" + std::to_string(rep), 5);
  eta.finished("expert_rep0", 5, 5, 0.2);
  eta.finished("expert_rep1", 5, 5, 180);
  EXPECT_NEAR(eta.seconds_left(), 5 + 180.0, kTol);
}

TEST(RunEta, EachKindOfDataHasItsOwnCost) {
  // DART's rounds train learners and cost more than the expert's pools.
  RunEta eta(1);
  for (int rep = 0; rep < 2; ++rep) {
    eta.planned("expert_rep" + std::to_string(rep), 1);
    eta.planned("dart_rounds5-10_rep" + std::to_string(rep), 1);
  }
  eta.finished("expert_rep0", 1, 1, 100);
  eta.finished("dart_rounds5-10_rep0", 1, 1, 400);
  EXPECT_EQ(eta.data_left(), 2u);
  EXPECT_NEAR(eta.seconds_left(), 2 * 1 + 100 + 400.0, kTol);
}

TEST(RunEta, AnAmountNotMadeYetCostsInProportionToItsAmount) {
  // The visual task's encoders: 250 points made in 100 s and 500 in 220 s
  // (0.427 s a point), 1000 points still to make: 427 s, not the 160 s
  // mean of the two made. Kinds without an amount keep the plain mean.
  RunEta eta(1);
  for (const char* id : {"demos250_rep0_prepared", "demos500_rep0_prepared", "demos1000_rep0_prepared"})
    eta.planned(id, 0);
  eta.planned("expert_rep0", 0);
  eta.finished("demos250_rep0_prepared", 0, 0, 100);
  eta.finished("demos500_rep0_prepared", 0, 0, 220);
  EXPECT_EQ(eta.data_left(), 2u);
  EXPECT_NEAR(eta.seconds_left(), 320.0 / 750.0 * 1000.0 + 160.0, 1e-6);
}

TEST(RunEta, DataAnEarlierProcessMadePricesTheItemsStillToMake) {
  // A resumed grid: rep 0's pool took 200 s by its record, rep 1's is to make.
  RunEta eta(1);
  EXPECT_FALSE(eta.data_priced());
  eta.data_present("expert_rep0", 200);
  eta.data_present("expert_rep0", 0.1);  // another run's record: it loaded the pool
  eta.planned("expert_rep0", 5);
  eta.planned("expert_rep1", 5);
  EXPECT_TRUE(eta.data_priced());
  EXPECT_EQ(eta.data_left(), 1u);
  EXPECT_NEAR(eta.data_seconds_left(), 200.0, kTol);
  EXPECT_NEAR(eta.seconds_left(), 2 * 5 + 200.0, kTol);
  // Items loaded in under a second say nothing of the cost of making one.
  RunEta loaded(1);
  loaded.data_present("expert_rep0", 0.5);
  loaded.planned("expert_rep1", 5);
  EXPECT_FALSE(loaded.data_priced());
  EXPECT_EQ(loaded.data_left(), 1u);
  EXPECT_NEAR(loaded.data_seconds_left(), 0.0, kTol);
}

TEST(RunEta, AFailedRunsDataLeavesTheTimeLeftUnlessAnotherRunNeedsIt) {
  RunEta eta(1);
  eta.data_present("d", 100);
  eta.planned("demos5_rep0", 10);
  eta.planned("demos5_rep1", 10);
  eta.planned("demos5_rep1", 10);
  EXPECT_EQ(eta.data_left(), 2u);
  eta.dropped("demos5_rep0", 10);  // its data is needed by no other run
  EXPECT_EQ(eta.data_left(), 1u);
  eta.dropped("demos5_rep1", 10);  // another run still needs this one's
  EXPECT_EQ(eta.data_left(), 1u);
  EXPECT_NEAR(eta.seconds_left(), 10 + 100.0, kTol);
}

TEST(RunEta, NoMoreJobsThanRunsLeft) {
  RunEta eta(2);
  eta.data_present("d");
  eta.planned("d", 10);
  eta.planned("d", 30);
  eta.finished("d", 10, 10, 0);
  EXPECT_NEAR(eta.seconds_left(), 30.0, kTol);  // one run left: one job works on it
}

}  // namespace
}  // namespace stablebc::experiments
