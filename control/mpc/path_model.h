#pragma once
// The MPC's prediction model: the shared vehicle model (models::ComputeStateDerivative, called
// as is) in path coordinates. The only equations written here are the path-coordinate kinematics
// of the body relative to a reference curve of curvature kappa(s):
//   s'  = (vx cos(mu) - vy sin(mu)) / (1 - n kappa(s))      progress along the path
//   n'  =  vx sin(mu) + vy cos(mu)                           lateral offset, left positive
//   mu' =  r - kappa(s) s'                                   heading error (car minus path)
// The path state reuses models::StateIndex: slots kX, kY, kPsi hold s, n, mu; the rest (body
// velocities, yaw rate, actuator states) are the model's own. Everything is templated on the
// scalar so the NLP differentiates it with (nested) AutoDiff.

#include <array>

#include "control/mpc/path_reference.h"
#include "models/single_track.h"
#include "models/tyre.h"

namespace chicane::control::mpc {

inline constexpr int kNumPathStates = models::kNumStates;
enum PathStateIndex : int { kS = models::kX, kN = models::kY, kMu = models::kPsi };
/// MPC inputs: road-wheel steering command, throttle command, one brake pressure command applied
/// to both axles (the front/rear bias is in the vehicle file's brake torque gains).
enum InputIndex : int { kSteerCmd = 0, kThrottleCmd, kBrakeCmd, kNumInputs };

template <typename T>
using PathState = std::array<T, kNumPathStates>;
template <typename T>
using InputVector = std::array<T, kNumInputs>;

/// Additive model error of the prediction ("disturbance"), constant over the horizon: added to
/// the model's body accelerations (derivatives of vx, vy, r). Offset-free MPC estimates it from
/// the measured prediction error. Constant terms: the Jacobian and Hessian are unchanged.
struct PredictionDisturbance {
  double vx_dot_mps2 = 0.0;        ///< added to d vx / dt (body frame)
  double vy_dot_mps2 = 0.0;        ///< added to d vy / dt (body frame)
  double yaw_accel_radps2 = 0.0;   ///< added to d r / dt
};

/// What the model needs besides state and input, fixed over a solve.
struct ModelContext {
  const models::VehicleParams* params = nullptr;
  const PathReference* ref = nullptr;
  int gear = 1;                 ///< held over the horizon
  double friction_scale = 1.0;  ///< the controller's belief of the road friction
  PredictionDisturbance disturbance;  ///< additive model error, zero by default
};

/// The body part: the shared model's derivative of vx, vy, r and the actuator states (slots
/// kVx..kBrakeRear of *zdot; the other slots are left alone), plus the context's additive
/// disturbance on vx, vy, r. Depends on s only through the bank.
template <typename T>
void ComputeBodyDerivative(const ModelContext& c, const PathState<T>& z, const InputVector<T>& u, PathState<T>* zdot,
                           models::ModelOutputs<T>* outputs = nullptr) {
  models::StateVector<T> x;
  for (int i = 0; i < kNumPathStates; ++i) x[i] = z[static_cast<std::size_t>(i)];
  x[models::kX] = T(0.0);
  x[models::kY] = T(0.0);
  x[models::kPsi] = T(0.0);  // the body-velocity dynamics do not depend on the world pose
  models::Input<T> in;
  in.steer_cmd_rad = u[kSteerCmd];
  in.throttle_cmd_pct = u[kThrottleCmd];
  in.brake_front_cmd_kPa = u[kBrakeCmd];
  in.brake_rear_cmd_kPa = u[kBrakeCmd];
  in.gear = c.gear;
  in.torque_cut = false;
  models::Road<T> road;
  road.bank_rad = c.ref->Interpolate(c.ref->bank_rad, z[kS]);
  road.friction_scale = T(c.friction_scale);
  models::StateVector<T> xdot;
  models::ComputeStateDerivative(*c.params, x, in, road, &xdot, outputs);
  for (int i = models::kVx; i < kNumPathStates; ++i) (*zdot)[static_cast<std::size_t>(i)] = xdot[i];
  (*zdot)[models::kVx] += c.disturbance.vx_dot_mps2;
  (*zdot)[models::kVy] += c.disturbance.vy_dot_mps2;
  (*zdot)[models::kYawRate] += c.disturbance.yaw_accel_radps2;
}

/// The path-coordinate kinematics (slots kS, kN, kMu of *zdot): the only equations of this folder.
template <typename T>
void ComputePathKinematics(const ModelContext& c, const PathState<T>& z, PathState<T>* zdot) {
  using models::math::cos;
  using models::math::sin;
  const T& n = z[kN];
  const T& mu = z[kMu];
  const T& vx = z[models::kVx];
  const T& vy = z[models::kVy];
  const T kappa = c.ref->Interpolate(c.ref->kappa_radpm, z[kS]);
  const T s_dot = (vx * cos(mu) - vy * sin(mu)) / (1.0 - n * kappa);
  PathState<T>& d = *zdot;
  d[kS] = s_dot;
  d[kN] = vx * sin(mu) + vy * cos(mu);
  d[kMu] = z[models::kYawRate] - kappa * s_dot;
}

template <typename T>
void ComputePathStateDerivative(const ModelContext& c, const PathState<T>& z, const InputVector<T>& u,
                                PathState<T>* zdot, models::ModelOutputs<T>* outputs = nullptr) {
  ComputeBodyDerivative(c, z, u, zdot, outputs);
  ComputePathKinematics(c, z, zdot);
}

/// One control interval of length dt with the input held: `substeps` classical RK4 steps.
template <typename T>
void IntegrateInterval(const ModelContext& c, const PathState<T>& z0, const InputVector<T>& u, double dt,
                       int substeps, PathState<T>* z1) {
  const double h = dt / substeps;
  PathState<T> y = z0;
  PathState<T> a, k1, k2, k3, k4;
  for (int step = 0; step < substeps; ++step) {
    ComputePathStateDerivative(c, y, u, &k1);
    for (std::size_t i = 0; i < y.size(); ++i) a[i] = y[i] + (0.5 * h) * k1[i];
    ComputePathStateDerivative(c, a, u, &k2);
    for (std::size_t i = 0; i < y.size(); ++i) a[i] = y[i] + (0.5 * h) * k2[i];
    ComputePathStateDerivative(c, a, u, &k3);
    for (std::size_t i = 0; i < y.size(); ++i) a[i] = y[i] + h * k3[i];
    ComputePathStateDerivative(c, a, u, &k4);
    for (std::size_t i = 0; i < y.size(); ++i) y[i] = y[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  *z1 = y;
}

/// Tyre utilisation of one axle on the friction ellipse, (Fx / Fx_max)^2 + (Fy / Fy_max)^2, with
/// Fx_max = mu_x Fz and Fy_max the pure-slip peak (Pacejka D(Fz) Fz, or mu_x Fz for the linear
/// tyre), from the model's own outputs. 1 means the tyre is at its limit.
template <typename T>
T AxleUtilisation(const models::AxleTyreParams& t, double friction_scale, const T& fz, const T& fx, const T& fy) {
  const T fx_max = t.longitudinal_friction_coeff * friction_scale * fz;
  const T fy_max = (t.model == models::TyreModel::kPacejka)
                       ? T(models::PacejkaPeakFactor(t, T(0.5 * fz)) * friction_scale * fz)
                       : fx_max;
  const T rx = fx / fx_max;
  const T ry = fy / fy_max;
  return rx * rx + ry * ry;
}

/// Front and rear tyre utilisation at path state z. The tyre forces depend on s (bank), vx, vy,
/// r, the steering angle and the throttle/brake states only: not on n, mu or the inputs.
template <typename T>
void ComputeUtilisation(const ModelContext& c, const PathState<T>& z, T* front, T* rear) {
  InputVector<T> u{T(0.0), T(0.0), T(0.0)};
  u[kSteerCmd] = z[models::kSteer];
  PathState<T> zdot;
  models::ModelOutputs<T> o;
  ComputeBodyDerivative(c, z, u, &zdot, &o);
  *front = AxleUtilisation(c.params->tyre_front, c.friction_scale, o.normal_load_front_N, o.tyre_force_x_front_N,
                           o.tyre_force_y_front_N);
  *rear = AxleUtilisation(c.params->tyre_rear, c.friction_scale, o.normal_load_rear_N, o.tyre_force_x_rear_N,
                          o.tyre_force_y_rear_N);
}

}  // namespace chicane::control::mpc
