#pragma once
// Test helpers for the model tests: default parameters and a steady-state cornering solver that
// finds (vy, r) with vy' = r' = 0 at fixed forward speed and steering by Newton's method on the
// model's own derivative, with the Jacobian from the AutoDiff scalar.

#include <Eigen/Dense>

#include "models/single_track.h"
#include "models/vehicle_params.h"

namespace chicane::models::testing {

inline VehicleParams DefaultParams() { return LoadVehicleParams(DefaultVehicleFile()); }

/// Parameters for comparison with linear-model formulas: linear tyres, no drag or rolling
/// resistance, no engine drag.
inline VehicleParams LinearTyreParams() {
  VehicleParams p = DefaultParams();
  p.tyre_front.model = TyreModel::kLinear;
  p.tyre_rear.model = TyreModel::kLinear;
  p.drag_area_m2 = 0.0;
  p.rolling_resistance_coeff = 0.0;
  p.engine_drag_torque_Nm = 0.0;
  p.engine_drag_torque_per_krpm_Nm = 0.0;
  return p;
}

struct SteadyState {
  StateVector<double> x;
  ModelOutputs<double> out;
  bool converged = false;
};

/// Neutral gear, zero throttle and brakes, the steering state at its command.
inline SteadyState SolveSteadyCornering(const VehicleParams& p, double vx, double delta,
                                        const Road<double>& road = {}) {
  using AD = AutoDiff<2>;
  SteadyState s;
  s.x = StateVector<double>::Zero();
  s.x[kVx] = vx;
  s.x[kSteer] = delta;
  s.x[kYawRate] = vx * delta / p.wheelbase_m();
  Input<AD> u;
  u.steer_cmd_rad = delta;
  u.gear = 0;
  Road<AD> road_ad;
  road_ad.bank_rad = road.bank_rad;
  road_ad.friction_scale = road.friction_scale;
  for (int it = 0; it < 50; ++it) {
    StateVector<AD> xa = s.x.cast<AD>();
    xa[kVy] = AD(s.x[kVy], 2, 0);
    xa[kYawRate] = AD(s.x[kYawRate], 2, 1);
    StateVector<AD> d;
    ComputeStateDerivative(p, xa, u, road_ad, &d);
    Eigen::Vector2d f(d[kVy].value(), d[kYawRate].value());
    Eigen::Matrix2d J;
    J.row(0) = d[kVy].derivatives().transpose();
    J.row(1) = d[kYawRate].derivatives().transpose();
    const Eigen::Vector2d step = J.fullPivLu().solve(-f);
    s.x[kVy] += step[0];
    s.x[kYawRate] += step[1];
    if (step.norm() < 1e-13) {
      s.converged = true;
      break;
    }
  }
  Input<double> ud;
  ud.steer_cmd_rad = delta;
  ud.gear = 0;
  StateVector<double> d;
  ComputeStateDerivative(p, s.x, ud, road, &d, &s.out);
  return s;
}

}  // namespace chicane::models::testing
