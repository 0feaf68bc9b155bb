#pragma once
// Engine, gearbox and final drive of the rear-wheel-driven AV-24, templated on the scalar.
// The engine speed follows the rear wheels through the engaged gear (rigid drivetrain); below idle
// the clutch slips and the engine holds idle speed, so torque is available at standstill.
// Throttle is the fraction of the torque available at the current engine speed (the usual reading
// of the Raptor's accelerator command; not public for the AV-24).

#include "models/scalar.h"
#include "models/vehicle_params.h"

namespace chicane::models {

/// Full-load engine torque at engine speed rpm, linear between the curve's points, zero at and
/// beyond the rev limit [Nm].
template <typename T>
T FullLoadTorque(const VehicleParams& p, const T& rpm) {
  const auto& n = p.torque_curve_rpm;
  const auto& tq = p.torque_curve_Nm;
  const double v = ValueOf(rpm);
  if (v >= p.rev_limit_rpm) return T(0.0);
  if (v <= n.front()) return T(tq.front());
  for (std::size_t i = 1; i < n.size(); ++i) {
    if (v <= n[i]) {
      const double slope = (tq[i] - tq[i - 1]) / (n[i] - n[i - 1]);
      return tq[i - 1] + slope * (rpm - n[i - 1]);
    }
  }
  return T(tq.back());
}

/// Overall ratio engine speed / wheel speed in gear g (1-based), 0 in neutral.
inline double OverallRatio(const VehicleParams& p, int gear) {
  if (gear < 1 || gear > p.num_gears()) return 0.0;
  return p.gear_ratios[static_cast<std::size_t>(gear - 1)] * p.final_drive_ratio;
}

/// Engine speed from forward speed in gear g, floored at idle [rpm].
template <typename T>
T EngineSpeedRpm(const VehicleParams& p, const T& vx, int gear) {
  const double ratio = OverallRatio(p, gear);
  const T wheel_rpm = vx / p.tyre_rear.radius_m * (60.0 / (2.0 * 3.14159265358979323846));
  return math::Max(T(wheel_rpm * ratio), p.idle_speed_rpm);
}

template <typename T>
struct PowertrainOutput {
  T engine_speed_rpm;
  T engine_torque_Nm;  ///< at the crankshaft, drag included
  T wheel_force_N;     ///< drive force at the rear contact patch (negative = engine braking)
};

template <typename T>
PowertrainOutput<T> ComputePowertrain(const VehicleParams& p, const T& vx, const T& throttle_pct,
                                      int gear, bool torque_cut) {
  PowertrainOutput<T> out;
  out.engine_speed_rpm = EngineSpeedRpm(p, vx, gear);
  const double ratio = OverallRatio(p, gear);
  if (ratio == 0.0) {
    out.engine_torque_Nm = T(0.0);
    out.wheel_force_N = T(0.0);
    return out;
  }
  const T throttle = math::Clamp(T(throttle_pct / 100.0), 0.0, 1.0);
  const T drive = torque_cut ? T(0.0) : T(throttle * FullLoadTorque(p, out.engine_speed_rpm));
  // Engine drag acts only while the wheels turn the engine (above idle, clutch closed).
  T drag = T(0.0);
  if (ValueOf(out.engine_speed_rpm) > p.idle_speed_rpm) {
    drag = (p.engine_drag_torque_Nm + p.engine_drag_torque_per_krpm_Nm * out.engine_speed_rpm / 1000.0) *
           (1.0 - throttle);
  }
  out.engine_torque_Nm = drive - drag;
  const double eta = p.gear_efficiencies[static_cast<std::size_t>(gear - 1)];
  out.wheel_force_N = out.engine_torque_Nm * ratio * eta / p.tyre_rear.radius_m;
  return out;
}

/// Largest drive force at the rear contact patch at forward speed vx, over all gears at the given
/// throttle (no shift in progress) [N]; writes the gear that gives it to *best_gear if not null.
/// Zero beyond the rev limit in every gear. Used by the planner's speed profile.
template <typename T>
T MaxDriveForce(const VehicleParams& p, const T& vx, const T& throttle_pct, int* best_gear = nullptr) {
  T best = ComputePowertrain(p, vx, throttle_pct, 1, false).wheel_force_N;
  int gear = 1;
  for (int g = 2; g <= p.num_gears(); ++g) {
    const T f = ComputePowertrain(p, vx, throttle_pct, g, false).wheel_force_N;
    if (ValueOf(f) > ValueOf(best)) {
      best = f;
      gear = g;
    }
  }
  if (best_gear != nullptr) *best_gear = gear;
  return best;
}

/// Discrete gearbox: a requested gear engages after shift_time_s, with the drive torque cut
/// meanwhile. Updated by the simulator at control steps, never inside the ODE.
struct GearboxState {
  int engaged_gear = 1;
  int target_gear = 1;
  double shift_remaining_s = 0.0;
  bool shifting() const { return shift_remaining_s > 0.0; }
};

/// Advances the gearbox by dt seconds with the requested gear (clamped to 0..num_gears).
inline void UpdateGearbox(const VehicleParams& p, int requested_gear, double dt_s, GearboxState* g) {
  if (requested_gear < 0) requested_gear = 0;
  if (requested_gear > p.num_gears()) requested_gear = p.num_gears();
  if (g->shifting()) {
    g->shift_remaining_s -= dt_s;
    if (g->shift_remaining_s <= 1e-12) {
      g->shift_remaining_s = 0.0;
      g->engaged_gear = g->target_gear;
    }
    return;
  }
  if (requested_gear != g->engaged_gear) {
    g->target_gear = requested_gear;
    g->shift_remaining_s = p.shift_time_s;
    if (p.shift_time_s <= 0.0) g->engaged_gear = requested_gear;
  }
}

}  // namespace chicane::models
