// Controller compute time as latency in the closed loop (SimConfig::controller_latency_*): the
// command computed from the state at t reaches the actuation at t + latency. A scripted step in
// the steering command at 1 s on the IMS start straight: the car's road-wheel angle answers it
// exactly the fixed latency later than without latency, on both actuation paths.
#include <gtest/gtest.h>

#include <cmath>

#include "control/controller_config.h"
#include "sim/closed_loop.h"

namespace chicane::sim {
namespace {

/// The baseline's throttle, brake and gear, with a scripted steering: 0 rad until step_t_s, then
/// step_rad (open loop, so the only thing that differs between runs is when the step arrives).
class SteeringStep final : public control::Controller {
 public:
  SteeringStep(double step_t_s, double step_rad) : inner_(control::LoadController("pp")), t_(step_t_s), rad_(step_rad) {}
  control::Status Step(const estimation::StateEstimate& s, const planning::LocalPath& p, double t,
                       control::Command* cmd) noexcept override {
    const control::Status st = inner_->Step(s, p, t, cmd);
    cmd->steer_rad = t + 1e-9 >= t_ ? rad_ : 0.0;
    return st;
  }
  void Reset() noexcept override { inner_->Reset(); }
  const char* name() const noexcept override { return "steering_step"; }

 private:
  std::unique_ptr<control::Controller> inner_;
  double t_, rad_;
};

const ClosedLoopSetup& Setup() {
  static const ClosedLoopSetup setup = [] {
    ClosedLoopSetup s = LoadClosedLoopSetup({});
    s.sim.plant.steering_sensor.sigma_rad = 0.0;
    return s;
  }();
  return setup;
}

struct StepRun {
  ClosedLoopSummary summary;
  double first_response_s = NAN;  ///< first log time the road-wheel angle exceeds 0.001 rad
};

StepRun RunStep(ActuationPath path, ControllerLatencyMode mode, double latency_s) {
  ClosedLoopSetup setup = Setup();
  setup.sim.controller_latency_mode = mode;
  setup.sim.controller_latency_s = latency_s;
  ClosedLoopOptions o;
  o.v_max_mps = 50.0;
  o.max_time_s = 1.5;
  o.log_rate_hz = 1000.0;
  o.actuation = path;
  SteeringStep c(1.0, 0.004);
  std::vector<LogRow> log;
  StepRun r;
  r.summary = RunClosedLoop(setup, &c, o, &log);
  double steer0 = log.front().steer_rad;
  for (const LogRow& row : log) {
    if (row.t_s < 0.9) steer0 = row.steer_rad;
    if (row.t_s > 0.9 && row.steer_rad - steer0 > 0.001) {
      r.first_response_s = row.t_s;
      break;
    }
  }
  return r;
}

TEST(ClosedLoopLatency, FixedLatencyDelaysTheFirstEffectByThatAmount) {
  for (ActuationPath path : {ActuationPath::kRaptor, ActuationPath::kDirect}) {
    SCOPED_TRACE(ToString(path));
    const StepRun a = RunStep(path, ControllerLatencyMode::kFixed, 0.0);
    const StepRun b = RunStep(path, ControllerLatencyMode::kFixed, 0.06);
    ASSERT_FALSE(std::isnan(a.first_response_s));
    ASSERT_FALSE(std::isnan(b.first_response_s));
    // Without latency: the 0.04 s steering dead time, then the 3 Hz lag (the Raptor path's 10 ms
    // steps apply the command at 1.00 s as well).
    EXPECT_GT(a.first_response_s, 1.04);
    EXPECT_LT(a.first_response_s, 1.10);
    EXPECT_NEAR(b.first_response_s - a.first_response_s, 0.06, 0.0015);
    EXPECT_EQ(a.summary.controller_latency_mode, "fixed");
    EXPECT_EQ(a.summary.controller_latency_p99_s, 0.0);
    EXPECT_DOUBLE_EQ(b.summary.controller_latency_p50_s, 0.06);
    EXPECT_DOUBLE_EQ(b.summary.controller_latency_max_s, 0.06);
    // The command stream stays continuous across the start (no stale-command stop, no emergency).
    EXPECT_TRUE(std::isnan(b.summary.can_writer_stop_t_s));
    EXPECT_TRUE(std::isnan(b.summary.raptor_emergency_t_s));
  }
}

TEST(ClosedLoopLatency, MeasuredLatencyIsTheStepsCpuTimeOnTheMillisecondGrid) {
  const StepRun m = RunStep(ActuationPath::kRaptor, ControllerLatencyMode::kMeasured, 0.0);
  EXPECT_EQ(m.summary.controller_latency_mode, "measured");
  EXPECT_GT(m.summary.controller_latency_samples, 70);
  // The baseline takes microseconds: every latency is rounded up to one 1 ms step of the grid
  // (a preempted step may take longer, but never less than one step).
  EXPECT_GE(m.summary.controller_latency_p50_s, kMeasuredLatencyGrid_s - 1e-12);
  const double steps = m.summary.controller_latency_max_s / kMeasuredLatencyGrid_s;
  EXPECT_NEAR(steps, std::round(steps), 1e-6);
  // The step still arrives 1 ms (one grid step) after the no-latency run's, give or take a
  // preemption.
  const StepRun a = RunStep(ActuationPath::kRaptor, ControllerLatencyMode::kFixed, 0.0);
  EXPECT_GE(m.first_response_s, a.first_response_s);
  EXPECT_LT(m.first_response_s, a.first_response_s + 0.03);
}

}  // namespace
}  // namespace chicane::sim
