// The MPC's prediction is the shared model: one interval of the MPC's path-coordinate RK4 equals
// the shared models::ComputeStateDerivative integrated in world coordinates with a fine RK4 on the
// same input, mapped to path coordinates exactly (straight line and circle).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "control/mpc/nmpc_options.h"
#include "control/mpc/path_model.h"
#include "models/vehicle_params.h"
#include "mpc_test_util.h"

namespace chicane::control::mpc {
namespace {

using testing::SyntheticPath;

struct Case {
  double radius_m;
  double speed_mps;
  double steer_cmd_rad;
  double throttle_pct;
  double brake_kPa;
};

/// Largest difference over one interval between the MPC's prediction with `substeps` and the
/// 0.1 ms world-frame reference, each state divided by its accuracy target: 1 mm in s and n,
/// 1e-4 rad in heading error and steering, 1e-3 m/s in vx and vy, 1e-3 rad/s in yaw rate,
/// 0.01 % throttle, 1 kPa brake pressure. Below 1 means within every target.
/// Fine classical RK4 in world coordinates of the shared model plus an additive body-acceleration
/// disturbance (the independent truth for PredictionDisturbance).
void IntegrateWorldDisturbed(const models::VehicleParams& p, const models::Input<double>& u,
                             const PredictionDisturbance& d, double duration_s, double h_max_s,
                             models::StateVector<double>* x) {
  const int steps = std::max(1, static_cast<int>(std::ceil(duration_s / h_max_s - 1e-9)));
  const double h = duration_s / steps;
  auto f = [&](const models::StateVector<double>& xs, models::StateVector<double>* xdot) {
    models::ComputeStateDerivative(p, xs, u, models::Road<double>{}, xdot);
    (*xdot)[models::kVx] += d.vx_dot_mps2;
    (*xdot)[models::kVy] += d.vy_dot_mps2;
    (*xdot)[models::kYawRate] += d.yaw_accel_radps2;
  };
  models::StateVector<double> k1, k2, k3, k4;
  for (int i = 0; i < steps; ++i) {
    f(*x, &k1);
    f(*x + 0.5 * h * k1, &k2);
    f(*x + 0.5 * h * k2, &k3);
    f(*x + h * k3, &k4);
    *x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

/// d_model is the MPC's disturbance, d_truth the one added to the world-frame reference.
double ScaledIntervalError(const models::VehicleParams& p, const Case& c, int substeps, double dt,
                           const PredictionDisturbance& d_model = {}, const PredictionDisturbance& d_truth = {}) {
  SyntheticPath path;
  path.radius_m = c.radius_m;
  const PathReference ref = path.Reference(0.0, 200, 2.0);
  // A car 0.5 m left of the path with a small heading error, in a mild transient.
  models::StateVector<double> x = models::StateVector<double>::Zero();
  path.ToWorld(20.0, 0.5, 0.01, &x[models::kX], &x[models::kY], &x[models::kPsi]);
  x[models::kVx] = c.speed_mps;
  x[models::kVy] = -0.1;
  x[models::kYawRate] = c.speed_mps * path.kappa() + 0.02;
  x[models::kSteer] = 0.01;
  x[models::kThrottle] = 20.0;
  x[models::kBrakeFront] = 100.0;
  x[models::kBrakeRear] = 100.0;

  models::Input<double> u;
  u.steer_cmd_rad = c.steer_cmd_rad;
  u.throttle_cmd_pct = c.throttle_pct;
  u.brake_front_cmd_kPa = c.brake_kPa;
  u.brake_rear_cmd_kPa = c.brake_kPa;
  u.gear = c.speed_mps > 40.0 ? 6 : (c.speed_mps > 25.0 ? 4 : 3);

  ModelContext ctx;
  ctx.params = &p;
  ctx.ref = &ref;
  ctx.gear = u.gear;
  ctx.disturbance = d_model;
  const PathState<double> z0 = testing::ToPathState(path, x, 0.0);
  PathState<double> z1;
  IntegrateInterval(ctx, z0, InputVector<double>{c.steer_cmd_rad, c.throttle_pct, c.brake_kPa}, dt, substeps, &z1);

  IntegrateWorldDisturbed(p, u, d_truth, dt, 1e-4, &x);
  const PathState<double> z_ref = testing::ToPathState(path, x, 0.0);
  double worst = 0.0;
  for (int i = 0; i < kNumPathStates; ++i) {
    const auto k = static_cast<std::size_t>(i);
    constexpr std::array<double, kNumPathStates> kTarget = {1e-3, 1e-3, 1e-4, 1e-3, 1e-3, 1e-3, 1e-4, 0.01, 1.0, 1.0};
    worst = std::max(worst, std::abs(z1[k] - z_ref[k]) / kTarget[k]);
  }
  return worst;
}

class PredictionTest : public ::testing::Test {
 protected:
  models::VehicleParams p = models::LoadVehicleParams(models::DefaultVehicleFile());
};

TEST_F(PredictionTest, OneIntervalMatchesFineWorldFrameReferenceAtDefaultSubsteps) {
  const NmpcOptions opt;
  // Straight and 400 m circle; from the minimum engage speed to above race speed; steering,
  // throttle and brake transients.
  for (double radius : {0.0, 400.0, 150.0}) {
    for (double v : {opt.min_engage_speed_mps, 30.0, 56.0, 70.0}) {
      const Case c{radius, v, 0.02, 40.0, 0.0};
      const Case b{radius, v, -0.01, 0.0, 1500.0};
      for (const Case& k : {c, b}) {
        const double e = ScaledIntervalError(p, k, opt.substeps_per_interval, opt.interval_s);
        EXPECT_LT(e, 1.0) << "radius " << radius << " m, speed " << v << " m/s, brake " << k.brake_kPa;
      }
    }
  }
}

TEST_F(PredictionTest, SingleFiftyMillisecondStepIsNotAccurateAtLowSpeed) {
  // Why the default uses sub-steps: one 50 ms RK4 step misses the fast yaw/side-slip modes at the
  // engage speed by far more than the three-step interval does.
  const NmpcOptions opt;
  const Case c{400.0, opt.min_engage_speed_mps, 0.02, 40.0, 0.0};
  const double one = ScaledIntervalError(p, c, 1, opt.interval_s);
  const double def = ScaledIntervalError(p, c, opt.substeps_per_interval, opt.interval_s);
  EXPECT_GT(one, 10.0 * def);
}

TEST_F(PredictionTest, DisturbanceShiftsOneIntervalByItsIntegral) {
  // A constant additive acceleration a on vx over one interval dt changes vx by a dt and s by
  // a dt^2 / 2 to first order (the model's own d(vx')/d(vx) ~ 0.1 1/s is the next order).
  const NmpcOptions opt;
  const double dt = opt.interval_s;
  SyntheticPath path;
  const PathReference ref = path.Reference(0.0, 200, 2.0);
  ModelContext ctx;
  ctx.params = &p;
  ctx.ref = &ref;
  ctx.gear = 6;
  PathState<double> z0{};
  z0[kS] = 20.0;
  z0[models::kVx] = 56.0;
  z0[models::kThrottle] = 30.0;
  const InputVector<double> u{0.0, 30.0, 0.0};
  PathState<double> nominal, disturbed;
  IntegrateInterval(ctx, z0, u, dt, opt.substeps_per_interval, &nominal);
  const double a = 0.4;
  ctx.disturbance.vx_dot_mps2 = a;
  IntegrateInterval(ctx, z0, u, dt, opt.substeps_per_interval, &disturbed);
  EXPECT_NEAR(disturbed[models::kVx] - nominal[models::kVx], a * dt, 0.02 * a * dt);
  EXPECT_NEAR(disturbed[kS] - nominal[kS], 0.5 * a * dt * dt, 0.05 * 0.5 * a * dt * dt);
  EXPECT_NEAR(disturbed[kN], nominal[kN], 1e-9);
  EXPECT_NEAR(disturbed[models::kVy], nominal[models::kVy], 1e-9);
  // A yaw acceleration b changes r by b dt and mu by b dt^2 / 2 to first order (the lateral
  // dynamics respond within the interval: a looser bound).
  ctx.disturbance = PredictionDisturbance{};
  const double b = 0.2;
  ctx.disturbance.yaw_accel_radps2 = b;
  IntegrateInterval(ctx, z0, u, dt, opt.substeps_per_interval, &disturbed);
  EXPECT_NEAR(disturbed[models::kYawRate] - nominal[models::kYawRate], b * dt, 0.5 * b * dt);
  EXPECT_GT(disturbed[models::kYawRate] - nominal[models::kYawRate], 0.0);
  EXPECT_NEAR(disturbed[kMu] - nominal[kMu], 0.5 * b * dt * dt, 0.5 * 0.5 * b * dt * dt);
}

TEST_F(PredictionTest, DisturbedIntervalMatchesFineWorldFrameReferenceWithTheSameDisturbance) {
  // All three terms at once, in transients on a circle: the path-coordinate prediction with the
  // disturbance equals the world-frame model with the same additive accelerations, within the
  // accuracy targets; the disturbance itself moves the prediction by far more than the targets.
  const NmpcOptions opt;
  const PredictionDisturbance d{0.3, -0.4, 0.2};
  for (double v : {opt.min_engage_speed_mps, 56.0}) {
    const Case c{400.0, v, 0.02, 40.0, 0.0};
    EXPECT_LT(ScaledIntervalError(p, c, opt.substeps_per_interval, opt.interval_s, d, d), 1.0) << "speed " << v;
    // The undisturbed prediction against the disturbed truth: clearly outside the targets.
    EXPECT_GT(ScaledIntervalError(p, c, opt.substeps_per_interval, opt.interval_s, {}, d), 5.0) << "speed " << v;
  }
}

TEST_F(PredictionTest, PathKinematicsOfAStraightRunAreExact) {
  // No steering, no slip: s advances by the distance travelled and n, mu stay put.
  SyntheticPath path;
  const PathReference ref = path.Reference(0.0);
  ModelContext ctx;
  ctx.params = &p;
  ctx.ref = &ref;
  ctx.gear = 6;
  PathState<double> z{};
  z[kN] = 1.5;
  z[models::kVx] = 50.0;
  PathState<double> zdot;
  ComputePathStateDerivative(ctx, z, InputVector<double>{0.0, 0.0, 0.0}, &zdot);
  EXPECT_DOUBLE_EQ(zdot[kS], 50.0);
  EXPECT_DOUBLE_EQ(zdot[kN], 0.0);
  EXPECT_DOUBLE_EQ(zdot[kMu], 0.0);
  // On a circle, a car on the path at the path's yaw rate keeps mu' = 0 and s' = vx / (1 - n k).
  SyntheticPath circle;
  circle.radius_m = 400.0;
  const PathReference cref = circle.Reference(0.0);
  ctx.ref = &cref;
  z[kN] = 2.0;
  z[models::kYawRate] = 50.0 / 398.0;  // radius of the car's own circle: R - n
  ComputePathStateDerivative(ctx, z, InputVector<double>{0.0, 0.0, 0.0}, &zdot);
  EXPECT_NEAR(zdot[kS], 50.0 / (1.0 - 2.0 / 400.0), 1e-12);
  EXPECT_NEAR(zdot[kMu], 0.0, 1e-12);
}

TEST(NmpcOptionsTest, DefaultsAreValidAndBadValuesNamed) {
  NmpcOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.interval_s = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("interval_s"), std::string::npos);
  o = NmpcOptions{};
  o.control_period_s = 0.1;  // longer than an interval
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("control_period_s"), std::string::npos);
}

TEST(PathReferenceTest, InterpolatesAndFillsFromLocalPathAcrossTheWrap) {
  planning::LocalPath path;
  path.size = 4;
  const double s_raw[] = {998.0, 999.0, 0.0, 1.0};  // closed track of 1000 m wraps between 2 and 3
  for (int i = 0; i < 4; ++i) {
    auto& q = path.points[static_cast<std::size_t>(i)];
    q.x_m = 1.0 * i;
    q.y_m = 0.0;
    q.s_m = s_raw[i];
    q.kappa_radpm = 0.001 * i;
    q.v_ref_mps = 50.0 + i;
    q.bank_rad = 0.0;
  }
  PathReference ref;
  ASSERT_TRUE(FillFromLocalPath(path, 5.0, 4.0, &ref));
  std::string error;
  EXPECT_TRUE(ref.IsValid(&error)) << error;
  ASSERT_EQ(ref.size, 4);
  EXPECT_DOUBLE_EQ(ref.s_m[3], 3.0);
  EXPECT_DOUBLE_EQ(ref.Interpolate(ref.v_ref_mps, 1.5), 51.5);
  EXPECT_DOUBLE_EQ(ref.Interpolate(ref.kappa_radpm, 10.0), 0.003);  // held past the end
  EXPECT_DOUBLE_EQ(ref.width_right_m[2], 4.0);
  // The car at the origin of B sits at s = 0 of this path; shift the path back by 0.4 m.
  for (int i = 0; i < 4; ++i) path.points[static_cast<std::size_t>(i)].x_m -= 0.4;
  EXPECT_NEAR(VehicleArcLength(path, ref), 0.4, 1e-12);
}

}  // namespace
}  // namespace chicane::control::mpc
