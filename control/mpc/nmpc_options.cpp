#include "control/mpc/nmpc_options.h"

#include <cmath>
#include <string>

namespace chicane::control::mpc {
namespace {

bool InRange(double v, double lo, double hi, bool lo_open, const char* key, std::string* error) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok && error != nullptr) {
    *error = std::string(key) + ": " + std::to_string(v) + " outside " + (lo_open ? "(" : "[") + std::to_string(lo) +
             ", " + std::to_string(hi) + "]";
  }
  return ok;
}
bool IntInRange(int v, int lo, int hi, const char* key, std::string* error) {
  const bool ok = v >= lo && v <= hi;
  if (!ok && error != nullptr) {
    *error = std::string(key) + ": " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  return ok;
}

}  // namespace

bool NmpcOptions::IsValid(std::string* error) const {
  const bool ok = IntInRange(horizon_steps, 2, 200, "horizon_steps", error) &&
                  InRange(interval_s, 0.0, 0.5, true, "interval_s", error) &&
                  IntInRange(substeps_per_interval, 1, 50, "substeps_per_interval", error) &&
                  InRange(control_period_s, 0.0, interval_s, true, "control_period_s", error) &&
                  InRange(min_engage_speed_mps, 1.0, 100.0, false, "min_engage_speed_mps", error) &&
                  InRange(actuator_delay_s, 0.0, 0.5, false, "actuator_delay_s", error) &&
                  InRange(friction_scale, 0.0, 2.0, true, "friction_scale", error) &&
                  InRange(steer_max_rad, 0.0, 1.0, true, "steer_max_rad", error) &&
                  InRange(throttle_max_pct, 0.0, 100.0, true, "throttle_max_pct", error) &&
                  InRange(brake_max_kPa, 0.0, 10000.0, true, "brake_max_kPa", error) &&
                  InRange(steer_rate_max_radps, 0.0, 10.0, true, "steer_rate_max_radps", error) &&
                  InRange(throttle_rate_max_pctps, 0.0, 1e4, true, "throttle_rate_max_pctps", error) &&
                  InRange(brake_rate_max_kPaps, 0.0, 1e6, true, "brake_rate_max_kPaps", error) &&
                  InRange(vehicle_half_width_m, 0.0, 5.0, false, "vehicle_half_width_m", error) &&
                  InRange(track_margin_m, 0.0, 5.0, false, "track_margin_m", error) &&
                  InRange(friction_utilisation_max, 0.0, 1.0, true, "friction_utilisation_max", error) &&
                  InRange(slack_l1_weight, 0.0, 1e8, false, "slack_l1_weight", error) &&
                  InRange(slack_l2_weight, 0.0, 1e8, false, "slack_l2_weight", error) &&
                  InRange(lateral_tolerance_m, 0.0, 100.0, true, "lateral_tolerance_m", error) &&
                  InRange(heading_tolerance_rad, 0.0, 10.0, true, "heading_tolerance_rad", error) &&
                  InRange(speed_tolerance_mps, 0.0, 100.0, true, "speed_tolerance_mps", error) &&
                  InRange(terminal_weight, 0.0, 1e3, false, "terminal_weight", error) &&
                  InRange(steer_step_tolerance_rad, 0.0, 1.0, true, "steer_step_tolerance_rad", error) &&
                  InRange(throttle_step_tolerance_pct, 0.0, 100.0, true, "throttle_step_tolerance_pct", error) &&
                  InRange(brake_step_tolerance_kPa, 0.0, 1e4, true, "brake_step_tolerance_kPa", error) &&
                  InRange(brake_cost_per_MPa, 0.0, 1e4, false, "brake_cost_per_MPa", error) &&
                  InRange(tolerance, 0.0, 1.0, true, "tolerance", error) &&
                  IntInRange(cold_max_iterations, 0, 10000, "cold_max_iterations", error) &&
                  IntInRange(max_iterations, 0, 1000, "max_iterations", error) &&
                  InRange(max_solve_time_s, 0.0, 1.0, false, "max_solve_time_s", error) &&
                  InRange(degraded_max_violation, 0.0, 1.0, true, "degraded_max_violation", error) &&
                  IntInRange(max_consecutive_failures, 1, 1000, "max_consecutive_failures", error) &&
                  IntInRange(print_level, 0, 12, "print_level", error) &&
                  IntInRange(derivative_threads, 1, 8, "derivative_threads", error);
  return ok;
}

}  // namespace chicane::control::mpc
