#include "control/longitudinal_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chicane::control {

bool LongitudinalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (reference_point_index < 0 || reference_point_index > 255) return fail("reference_point_index: outside [0, 255]");
  if (!in(throttle_deadband_mps, 0.0, 10.0)) return fail("throttle_deadband_mps: outside [0, 10]");
  if (!in(brake_deadband_mps, 0.0, 10.0)) return fail("brake_deadband_mps: outside [0, 10]");
  if (!in(throttle_max_pct, 1e-9, 100.0)) return fail("throttle_max_pct: outside (0, 100]");
  if (!in(brake_max_kPa, 1e-9, 20000.0)) return fail("brake_max_kPa: outside (0, 20000]");
  std::string why;
  if (!throttle_pid.IsValid(&why)) return fail("throttle_pid." + why);
  if (!brake_pid.IsValid(&why)) return fail("brake_pid." + why);
  return true;
}

LongitudinalController::LongitudinalController(const LongitudinalOptions& options)
    : options_(options), throttle_(options.throttle_pid), brake_(options.brake_pid) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::runtime_error("LongitudinalOptions: " + why);
}

void LongitudinalController::Reset() noexcept {
  throttle_.Reset();
  brake_.Reset();
  previous_mode_ = LongitudinalMode::kCoast;
}

LongitudinalResult LongitudinalController::Step(double v_ref_mps, double v_mps, double dt_s) noexcept {
  LongitudinalResult r;
  r.v_ref_mps = v_ref_mps;
  const double dv = v_ref_mps - v_mps;
  r.speed_error_mps = dv;
  if (!std::isfinite(dv) || !(dt_s > 0.0)) {
    // No usable speeds: no drive torque, and the brake decides nothing either (the caller's
    // status handling brakes).
    previous_mode_ = LongitudinalMode::kCoast;
    return r;
  }
  if (dv > options_.throttle_deadband_mps) {
    r.mode = LongitudinalMode::kThrottle;
    const double u = throttle_.Update(dv, dt_s, previous_mode_ != LongitudinalMode::kThrottle);
    r.throttle_pct = std::clamp(u, 0.0, options_.throttle_max_pct);
  } else if (dv < -options_.brake_deadband_mps) {
    r.mode = LongitudinalMode::kBrake;
    const double u = brake_.Update(dv, dt_s, previous_mode_ != LongitudinalMode::kBrake);
    r.brake_kPa = std::clamp(-u, 0.0, options_.brake_max_kPa);
  }
  previous_mode_ = r.mode;
  return r;
}

}  // namespace chicane::control
