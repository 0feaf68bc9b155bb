// The MPC's prediction is the shared model: one interval of the MPC's path-coordinate RK4 equals
// the shared models::ComputeStateDerivative integrated in world coordinates with a fine RK4 on the
// same input, mapped to path coordinates exactly (straight line and circle).

#include <gtest/gtest.h>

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
double ScaledIntervalError(const models::VehicleParams& p, const Case& c, int substeps, double dt) {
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
  const PathState<double> z0 = testing::ToPathState(path, x, 0.0);
  PathState<double> z1;
  IntegrateInterval(ctx, z0, InputVector<double>{c.steer_cmd_rad, c.throttle_pct, c.brake_kPa}, dt, substeps, &z1);

  testing::IntegrateWorld(p, u, dt, 1e-4, &x);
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
