// Comparison with the CommonRoad single-track model (commonroad-vehicle-models,
// PYTHON/vehiclemodels/unit_tests/test_derivatives.py): its published state, input and derivative
// for parameter set 2 (BMW 320i). CommonRoad's model is the linearised single-track model with
// load-proportional linear tyres (mu * C_S per unit load) and longitudinal load transfer from the
// input acceleration, which ours reproduces with linear tyres, no aero and no rolling resistance.
// Two modelling differences remain and bound the tolerance: CommonRoad linearises the slip angles
// and the steering projections (ours keeps atan and cos/sin of delta: relative effect ~2e-4 at this
// state), and it applies its acceleration along the velocity vector while ours acts along the body
// x axis through the rear tyres (its share of the sideslip rate, sin(beta) Fx / (m v), is removed
// before comparing).
#include <gtest/gtest.h>

#include <cmath>

#include "model_test_util.h"

namespace chicane::models {
namespace {

constexpr double kLbf = 4.4482216152605, kFt = 0.3048;  // CommonRoad's unit conversions

VehicleParams CommonRoadVehicle2() {
  VehicleParams p = testing::LinearTyreParams();
  p.mass_kg = kLbf / kFt * 74.91452;
  p.yaw_inertia_kg_m2 = kLbf * kFt * 1321.416;
  p.cg_to_front_axle_m = kFt * 3.793293;
  p.cg_to_rear_axle_m = kFt * 4.667707;
  p.cg_height_m = kFt * 2.01355;  // h_s, the height CommonRoad's ST model uses
  p.downforce_area_front_m2 = 0.0;
  p.downforce_area_rear_m2 = 0.0;
  p.gravity_mps2 = 9.81;
  // mu * C_S = p_dy1 * (-p_ky1 / p_dy1) = 21.92 per unit load, both axles.
  p.tyre_front.cornering_stiffness_per_load_per_rad = 21.92;
  p.tyre_rear.cornering_stiffness_per_load_per_rad = 21.92;
  // No friction ellipse in CommonRoad's model: make the longitudinal limit irrelevant.
  p.tyre_front.longitudinal_friction_coeff = 1e9;
  p.tyre_rear.longitudinal_friction_coeff = 1e9;
  // A flat torque curve so a known throttle gives a known drive force.
  for (double& t : p.torque_curve_Nm) t = 500.0;
  p.torque_curve_rpm.back() = 20000.0;
  p.rev_limit_rpm = 25000.0;
  p.steering_rate_limit_radps = 10.0;
  p.steering_max_angle_rad = 1.066;
  return p;
}

TEST(CommonRoad, PublishedSingleTrackDerivativeIsReproduced) {
  const VehicleParams p = CommonRoadVehicle2();
  // CommonRoad state [sx, sy, delta, v, psi, psi_dot, beta] and its published derivative.
  const double sx = 2.0233348142065677, sy = 0.0041907137716636, delta = 0.0197545248559617;
  const double v = 15.7216236334290116, psi = 0.0025857914776859, psi_dot = 0.0529001056654038;
  const double beta = 0.0033012170610298;
  const double f_gt[7] = {15.7213512030862397, 0.0925527979719355, 0.1500000000000000, 5.3536773276413925,
                          0.0529001056654038,  0.6435589397748606, 0.0313297971641291};
  // Input: steering rate 0.15 rad/s; acceleration 0.63 g, which CommonRoad's acceleration
  // constraint limits to a_max v_switch / v = 5.3537 m/s^2 at this speed (f_gt[3]).
  const double steer_rate = 0.15, accel = f_gt[3];

  StateVector<double> x = StateVector<double>::Zero();
  x[kX] = sx;
  x[kY] = sy;
  x[kPsi] = psi;
  x[kVx] = v * std::cos(beta);
  x[kVy] = v * std::sin(beta);
  x[kYawRate] = psi_dot;
  x[kSteer] = delta;
  Input<double> u;
  u.steer_cmd_rad = delta + steer_rate * p.steering_time_constant_s;
  u.gear = 1;
  const double drive_force = p.mass_kg * accel;
  const double per_pct = 500.0 * OverallRatio(p, 1) * p.gear_efficiencies[0] / p.tyre_rear.radius_m / 100.0;
  u.throttle_cmd_pct = drive_force / per_pct;
  x[kThrottle] = u.throttle_cmd_pct;
  StateVector<double> d;
  ModelOutputs<double> out;
  ComputeStateDerivative(p, x, u, Road<double>{}, &d, &out);
  ASSERT_NEAR(out.tyre_force_x_rear_N, drive_force, 1e-6);

  EXPECT_NEAR(d[kX], f_gt[0], 1e-12);
  EXPECT_NEAR(d[kY], f_gt[1], 1e-12);
  EXPECT_NEAR(d[kSteer], f_gt[2], 1e-12);
  EXPECT_NEAR(d[kPsi], f_gt[4], 1e-15);
  EXPECT_NEAR(d[kYawRate], f_gt[5], 1e-3 * std::abs(f_gt[5]));
  // Sideslip rate from the body accelerations, less the share of the body-x drive force.
  const double beta_dot = (x[kVx] * d[kVy] - x[kVy] * d[kVx]) / (v * v);
  const double fx_body = out.tyre_force_x_rear_N - out.tyre_force_y_front_N * std::sin(delta);
  const double beta_dot_along_velocity = beta_dot + std::sin(beta) * fx_body / (p.mass_kg * v);
  EXPECT_NEAR(beta_dot_along_velocity, f_gt[6], 1e-3 * std::abs(f_gt[6]));
  // The speed derivative along the velocity is the input acceleration up to the tyre projections.
  const double v_dot = (x[kVx] * d[kVx] + x[kVy] * d[kVy]) / v;
  EXPECT_NEAR(v_dot, f_gt[3], 0.01 * f_gt[3]);
}

}  // namespace
}  // namespace chicane::models
