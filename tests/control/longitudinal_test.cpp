#include <gtest/gtest.h>

#include "control/gear_shifter.h"
#include "control/longitudinal_controller.h"
#include "control/pid.h"

namespace chicane::control {
namespace {

constexpr double kDt = 0.02;  // 50 Hz

TEST(Pid, StepsByHand) {
  Pid pid(PidOptions{17.0, 16.0, 1.1, 0.5, 55.0});
  // e = 1 from rest: I = 0.02, u = 17 + 16 * 0.02 = 17.32 (no derivative on the first update).
  EXPECT_NEAR(pid.Update(1.0, kDt, true), 17.32, 1e-12);
  // e = 1.5: I = 0.05, u = 25.5 + 0.8 + 1.1 * 0.5 / 0.02 = 53.8.
  EXPECT_NEAR(pid.Update(1.5, kDt, false), 53.8, 1e-12);
  EXPECT_NEAR(pid.d_term(), 27.5, 1e-12);
}

TEST(Pid, IntegralStateBound) {
  Pid pid(PidOptions{17.0, 16.0, 1.1, 0.5, 55.0});
  double u = 0.0;
  for (int i = 0; i < 100; ++i) u = pid.Update(1.0, kDt, i == 0);  // unbounded I would be 2.0
  EXPECT_DOUBLE_EQ(pid.integral(), 0.5);
  EXPECT_NEAR(u, 17.0 + 16.0 * 0.5, 1e-12);
}

TEST(Pid, IntegralTermBound) {
  Pid pid(PidOptions{17.0, 16.0, 1.1, 1e6, 0.5});
  double u = 0.0;
  for (int i = 0; i < 100; ++i) u = pid.Update(1.0, kDt, i == 0);
  EXPECT_NEAR(pid.integral(), 2.0, 1e-12);
  EXPECT_NEAR(u, 17.5, 1e-12);
}

TEST(Pid, FreshDropsTheDerivativeButKeepsTheIntegral) {
  Pid pid(PidOptions{1.0, 1.0, 10.0, 100.0, 100.0});
  pid.Update(1.0, kDt, true);
  const double u = pid.Update(3.0, kDt, true);
  EXPECT_NEAR(u, 3.0 + (0.02 + 0.06), 1e-12);
}

TEST(Longitudinal, DeadbandsInMetresPerSecond) {
  LongitudinalController c(LongitudinalOptions{});
  LongitudinalResult r = c.Step(50.15, 50.0, kDt);  // dv = 0.15 < 0.2: engine braking
  EXPECT_EQ(r.mode, LongitudinalMode::kCoast);
  EXPECT_EQ(r.throttle_pct, 0.0);
  EXPECT_EQ(r.brake_kPa, 0.0);
  r = c.Step(49.65, 50.0, kDt);  // dv = -0.35 > -0.4: still coasting
  EXPECT_EQ(r.mode, LongitudinalMode::kCoast);
  EXPECT_EQ(r.brake_kPa, 0.0);
  r = c.Step(50.25, 50.0, kDt);  // dv = 0.25: 17 * 0.25 + 16 * 0.25 * 0.02 = 4.33 %
  EXPECT_EQ(r.mode, LongitudinalMode::kThrottle);
  EXPECT_NEAR(r.throttle_pct, 4.33, 1e-9);
  EXPECT_EQ(r.brake_kPa, 0.0);
}

TEST(Longitudinal, BrakeIsClampOfMinusPid) {
  LongitudinalController c(LongitudinalOptions{});
  LongitudinalResult r = c.Step(49.5, 50.0, kDt);  // dv = -0.5: -(300 * -0.5) = 150 kPa
  EXPECT_EQ(r.mode, LongitudinalMode::kBrake);
  EXPECT_NEAR(r.brake_kPa, 150.0, 1e-9);
  EXPECT_EQ(r.throttle_pct, 0.0);
  r = c.Step(49.4, 50.0, kDt);  // dv = -0.6: -(-180 + 2 * (-0.1) / 0.02) = 190 kPa
  EXPECT_NEAR(r.brake_kPa, 190.0, 1e-9);
  r = c.Step(40.0, 50.0, kDt);  // 3000 + ... kPa: clamped
  EXPECT_DOUBLE_EQ(r.brake_kPa, 1800.0);
}

TEST(Longitudinal, ThrottleCappedAt55Percent) {
  LongitudinalController c(LongitudinalOptions{});
  EXPECT_DOUBLE_EQ(c.Step(60.0, 50.0, kDt).throttle_pct, 55.0);
}

TEST(Longitudinal, BranchSwitchDoesNotKickTheDerivative) {
  LongitudinalController c(LongitudinalOptions{});
  c.Step(50.0 - 2.0, 50.0, kDt);              // braking
  const LongitudinalResult r = c.Step(51.0, 50.0, kDt);  // dv = +1: fresh throttle PID
  EXPECT_NEAR(r.throttle_pct, 17.32, 1e-9);
}

TEST(GearShifter, PapersThresholdsEveryGear) {
  const GearShiftOptions o;
  const double up[] = {4000, 4200, 4300, 4400, 4500};
  const double down[] = {2000, 2100, 2200, 2300, 2400};
  for (int g = 1; g <= 6; ++g) {
    if (g < 6) {
      GearShifter s(o);
      EXPECT_EQ(s.Step(up[g - 1] - 1.0, g, 0.0), g) << g;
      EXPECT_EQ(s.Step(up[g - 1] + 1.0, g, 0.0), g + 1) << g;
    }
    if (g > 1) {
      GearShifter s(o);
      EXPECT_EQ(s.Step(down[g - 2] + 1.0, g, 0.0), g) << g;
      EXPECT_EQ(s.Step(down[g - 2] - 1.0, g, 0.0), g - 1) << g;
    }
  }
  GearShifter top(o);
  EXPECT_EQ(top.Step(9000.0, 6, 0.0), 6);
  GearShifter first(o);
  EXPECT_EQ(first.Step(500.0, 1, 0.0), 1);
}

TEST(GearShifter, ShiftIntervalOf500ms) {
  GearShifter s(GearShiftOptions{});
  EXPECT_EQ(s.Step(4100.0, 1, 10.0), 2);
  EXPECT_EQ(s.Step(4300.0, 1, 10.2), 2);   // too soon
  EXPECT_EQ(s.Step(4300.0, 2, 10.49), 2);  // still too soon
  EXPECT_EQ(s.Step(4300.0, 2, 10.5), 3);
  EXPECT_EQ(s.Step(1000.0, 3, 10.7), 3);
  EXPECT_EQ(s.Step(1000.0, 3, 11.0), 2);
  s.Reset();
  EXPECT_EQ(s.Step(3000.0, 5, 11.1), 5);  // takes the reported gear after Reset
}

TEST(GearShifter, RejectsOverlappingThresholds) {
  GearShiftOptions o;
  o.downshift_rpm[2] = 4400.0;  // gear 4 down above gear 3 up
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(GearShifter{o}, std::runtime_error);
}

}  // namespace
}  // namespace chicane::control
