// sim::Scheduler: time order, registration order at equal times, exact periods, stop requests.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/scheduler.h"

namespace chicane::sim {
namespace {

TEST(SchedulerTest, RunsTasksInTimeOrderWithAdvanceBetweenEvents) {
  Scheduler s;
  std::vector<std::string> log;
  std::vector<double> advanced_to;
  s.SetAdvance([&](double t) {
    advanced_to.push_back(t);
    return true;
  });
  s.Add("fast", 0.01, [&](double t) {
    log.push_back("fast@" + std::to_string(static_cast<int>(std::lround(t * 1000))));
    return true;
  });
  s.Add("slow", 0.02, [&](double t) {
    log.push_back("slow@" + std::to_string(static_cast<int>(std::lround(t * 1000))));
    return true;
  });
  s.Add("phased", 0.02, [&](double t) {
    log.push_back("phased@" + std::to_string(static_cast<int>(std::lround(t * 1000))));
    return true;
  }, 0.005);
  s.Reset(0.0);
  const auto summary = s.RunUntil(0.04);
  const std::vector<std::string> expected = {"fast@0",  "slow@0",  "phased@5", "fast@10", "fast@20", "slow@20",
                                             "phased@25", "fast@30", "fast@40", "slow@40"};
  EXPECT_EQ(log, expected);
  const std::vector<double> times = {0.0, 0.005, 0.01, 0.02, 0.025, 0.03, 0.04};
  ASSERT_EQ(advanced_to.size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(advanced_to[i], times[i], 1e-15);
  EXPECT_EQ(summary.events, 7);
  EXPECT_EQ(summary.reason, Scheduler::StopReason::kReachedEnd);
}

TEST(SchedulerTest, PeriodsDoNotDriftOverLongRuns) {
  // 1/60 s is not a whole number of nanoseconds; it is rounded once (to 16666667 ns), and the k-th
  // run is at exactly k * 16666667 ns, not a sum of floating-point increments. The run at
  // k = 216000 would be at 3600.000072 s, past the end.
  Scheduler s;
  int count = 0;
  double last = 0.0;
  s.Add("60Hz", 1.0 / 60.0, [&](double t) {
    ++count;
    last = t;
    return true;
  });
  s.Reset(0.0);
  s.RunUntil(3600.0);
  EXPECT_EQ(count, 216000);
  EXPECT_NEAR(last, 215999 * 16666667e-9, 1e-9);
}

TEST(SchedulerTest, ZeroOrderHoldBetweenProducerAndConsumer) {
  // A 10 Hz producer and a 50 Hz consumer: the consumer sees each value for five runs.
  Scheduler s;
  double held = -1.0;
  std::vector<double> seen;
  s.Add("producer", 0.1, [&](double t) {
    held = t;
    return true;
  });
  s.Add("consumer", 0.02, [&](double) {
    seen.push_back(held);
    return true;
  });
  s.Reset(0.0);
  s.RunUntil(0.19);
  ASSERT_EQ(seen.size(), 10u);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_NEAR(seen[i], i < 5 ? 0.0 : 0.1, 1e-12);
}

TEST(SchedulerTest, StopsWhenATaskOrTheAdvanceSaysSo) {
  Scheduler s;
  int runs = 0;
  s.Add("stopper", 0.1, [&](double t) {
    ++runs;
    return t < 0.25;
  });
  s.Reset(0.0);
  auto summary = s.RunUntil(10.0);
  EXPECT_EQ(summary.reason, Scheduler::StopReason::kTaskStopped);
  EXPECT_STREQ(summary.stopped_by, "stopper");
  EXPECT_NEAR(summary.t_s, 0.3, 1e-12);
  EXPECT_EQ(runs, 4);

  Scheduler s2;
  s2.Add("task", 0.1, [](double) { return true; });
  s2.SetAdvance([](double t) { return t < 0.5; });
  s2.Reset(0.0);
  summary = s2.RunUntil(10.0);
  EXPECT_EQ(summary.reason, Scheduler::StopReason::kAdvanceStopped);
  EXPECT_NEAR(summary.t_s, 0.5, 1e-12);
}

TEST(SchedulerTest, RejectsBadPeriods) {
  Scheduler s;
  EXPECT_THROW(s.Add("zero", 0.0, [](double) { return true; }), std::runtime_error);
  EXPECT_THROW(s.Add("nan", std::nan(""), [](double) { return true; }), std::runtime_error);
  EXPECT_THROW(s.Add("phase", 0.1, [](double) { return true; }, -1.0), std::runtime_error);
  EXPECT_THROW(s.Add("empty", 0.1, Scheduler::Task{}), std::runtime_error);
}

}  // namespace
}  // namespace chicane::sim
