#include "estimation/dead_reckoning.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chicane::estimation {
namespace {

// Truth: a rigid body at constant body velocity (vx, vy) and yaw rate r moves its CoG on a circle
// of radius V / r (V = |v|) around a fixed centre, its velocity direction psi + atan2(vy, vx).
struct Circle {
  double vx, vy, r, x0, y0, psi0;
  double V() const { return std::hypot(vx, vy); }
  double course(double t) const { return psi0 + r * t + std::atan2(vy, vx); }
  double cx() const { return x0 + V() / r * -std::sin(course(0.0)); }
  double cy() const { return y0 + V() / r * std::cos(course(0.0)); }
  double x(double t) const { return cx() + V() / r * std::sin(course(t)); }
  double y(double t) const { return cy() - V() / r * std::cos(course(t)); }
  StateEstimate At(double t) const {
    StateEstimate s;
    s.t_s = t;
    s.x_m = x(t);
    s.y_m = y(t);
    s.psi_rad = psi0 + r * t;
    s.vx_mps = vx;
    s.vy_mps = vy;
    s.yaw_rate_radps = r;
    s.valid = true;
    return s;
  }
  // Wheel rolling speeds of a rigid body without slip, track width tw: vx -+ r tw / 2 at the
  // rear; the front wheels see the same x components, rotated by the steering (not needed here).
  OdometrySample Odo(double t, double tw, double gyro_bias) const {
    OdometrySample o;
    o.t_s = t;
    o.yaw_rate_radps = r + gyro_bias;
    o.wheel_speed_rl_mps = vx - 0.5 * tw * r;
    o.wheel_speed_rr_mps = vx + 0.5 * tw * r;
    o.wheel_speed_fl_mps = o.wheel_speed_rl_mps;
    o.wheel_speed_fr_mps = o.wheel_speed_rr_mps;
    return o;
  }
};

TEST(DeadReckoning, ReproducesAnExactCircle) {
  const Circle c{50.0, 0.4, 50.0 / 210.0, 120.0, -35.0, 0.7};  // 210 m radius at 50 m/s, 0.46 deg sideslip
  DeadReckoner dr;
  ASSERT_TRUE(dr.SetAnchor(c.At(0.0)));
  StateEstimate e;
  for (int k = 1; k <= 500; ++k) {  // 5 s at 100 Hz, 250 m, over a full quarter of the circle
    const double t = 0.01 * k;
    ASSERT_TRUE(dr.Propagate(c.Odo(t, 1.64, 0.0), &e));
  }
  EXPECT_NEAR(e.x_m, c.x(5.0), 1e-8);
  EXPECT_NEAR(e.y_m, c.y(5.0), 1e-8);
  EXPECT_NEAR(e.psi_rad, std::remainder(c.psi0 + c.r * 5.0, 2 * M_PI), 1e-12);
  EXPECT_NEAR(e.vx_mps, 50.0, 1e-12);
  EXPECT_NEAR(e.vy_mps, 0.4, 1e-12);
  EXPECT_TRUE(e.dead_reckoned);
  EXPECT_TRUE(e.valid);
}

TEST(DeadReckoning, GyroBiasGrowsTheErrorAsTheArcPredicts) {
  // True motion straight along +x at 50 m/s; a gyro bias b makes the estimate an arc of radius
  // V / b: lateral error (V / b)(1 - cos(b t)) ~ V b t^2 / 2 = 0.1 m after 2 s for b = 1e-3 rad/s.
  const double b = 1e-3, V = 50.0, T = 2.0;
  StateEstimate anchor;
  anchor.valid = true;
  anchor.vx_mps = V;
  DeadReckoner dr;
  dr.SetAnchor(anchor);
  StateEstimate e;
  for (int k = 1; k <= 200; ++k) {
    OdometrySample o;
    o.t_s = 0.01 * k;
    o.yaw_rate_radps = b;
    o.wheel_speed_rl_mps = o.wheel_speed_rr_mps = V;
    dr.Propagate(o, &e);
  }
  EXPECT_NEAR(e.y_m, V / b * (1.0 - std::cos(b * T)), 1e-9);
  EXPECT_NEAR(e.y_m, 0.1, 1e-4);
  EXPECT_NEAR(e.psi_rad, b * T, 1e-12);
}

TEST(DeadReckoning, NoAnchorNoEstimateAndTimesOut) {
  DeadReckoningOptions o;
  o.max_duration_s = 1.0;
  DeadReckoner dr(o);
  StateEstimate e;
  OdometrySample odo;
  odo.t_s = 0.1;
  EXPECT_FALSE(dr.Propagate(odo, &e));
  StateEstimate bad;  // valid = false
  EXPECT_FALSE(dr.SetAnchor(bad));
  StateEstimate good;
  good.valid = true;
  ASSERT_TRUE(dr.SetAnchor(good));
  odo.t_s = 0.5;
  ASSERT_TRUE(dr.Propagate(odo, &e));
  EXPECT_TRUE(e.valid);
  odo.t_s = 0.4;  // backwards in time
  EXPECT_FALSE(dr.Propagate(odo, &e));
  odo.t_s = 1.2;
  ASSERT_TRUE(dr.Propagate(odo, &e));
  EXPECT_FALSE(e.valid);
  EXPECT_TRUE(e.dead_reckoned);
}

}  // namespace
}  // namespace chicane::estimation

namespace chicane::estimation {
namespace {

TEST(DeadReckoning, FuseBlendsTowardTheFix) {
  DeadReckoner dr;
  StateEstimate a;
  a.valid = true;
  a.vx_mps = 10.0;
  dr.SetAnchor(a);
  StateEstimate e;
  OdometrySample o;
  o.t_s = 1.0;
  o.wheel_speed_rl_mps = o.wheel_speed_rr_mps = 10.0;
  dr.Propagate(o, &e);  // x = 10 m
  StateEstimate fix;
  fix.valid = true;
  fix.t_s = 1.0;
  fix.x_m = 12.0;
  fix.y_m = -1.0;
  fix.psi_rad = 0.1;
  fix.vx_mps = 10.0;
  ASSERT_TRUE(dr.Fuse(fix, 0.25, 0.5));
  EXPECT_NEAR(dr.current().x_m, 10.0 + 0.25 * 2.0, 1e-12);
  EXPECT_NEAR(dr.current().y_m, -0.25, 1e-12);
  EXPECT_NEAR(dr.current().psi_rad, 0.05, 1e-12);
  EXPECT_FALSE(dr.current().dead_reckoned);
  // Across the +-pi seam the heading blends the short way.
  fix.psi_rad = -3.1;
  StateEstimate b = fix;
  b.psi_rad = 3.1;
  dr.SetAnchor(b);
  dr.Fuse(fix, 1.0, 0.5);
  EXPECT_NEAR(std::abs(dr.current().psi_rad), M_PI, 1e-9);
  // A fix at another time re-anchors.
  fix.t_s = 5.0;
  dr.Fuse(fix, 0.1, 0.1);
  EXPECT_DOUBLE_EQ(dr.current().x_m, 12.0);
}

TEST(DeadReckoning, FusingNoisyHeadingsAveragesThem) {
  // Straight line at psi = 0; fixes with heading noise +-0.003 rad alternating. Gain 0.1 leaves a
  // bounded ripple of about 0.003 * 0.1 / (2 - 0.1) * 2 < 0.0004 rad instead of 0.003.
  DeadReckoner dr;
  StateEstimate a;
  a.valid = true;
  a.vx_mps = 50.0;
  dr.SetAnchor(a);
  StateEstimate e;
  double worst = 0.0;
  for (int k = 1; k <= 200; ++k) {
    OdometrySample o;
    o.t_s = 0.05 * k;
    o.wheel_speed_rl_mps = o.wheel_speed_rr_mps = 50.0;
    dr.Propagate(o, &e);
    StateEstimate fix;
    fix.valid = true;
    fix.t_s = o.t_s;
    fix.x_m = e.x_m;
    fix.psi_rad = (k % 2 ? 0.003 : -0.003);
    fix.vx_mps = 50.0;
    dr.Fuse(fix, 0.5, 0.1);
    if (k > 50) worst = std::max(worst, std::abs(dr.current().psi_rad));
  }
  EXPECT_LT(worst, 0.0004);
  EXPECT_GT(worst, 0.0001);
}

}  // namespace
}  // namespace chicane::estimation
