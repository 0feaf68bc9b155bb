#pragma once
// Open-loop manoeuvres on the full model (the `chicane maneuver` command's work).
//
// Each manoeuvre runs a sim::Plant under a sim::Scheduler: every enabled sensor at its rate and a
// manoeuvre "driver" at the controller rate that computes the command from the true state (a test
// rig, not the autonomy stack), logs a row, and decides when to stop.
//   steady-state      constant road-wheel steering, speed held by a PI throttle/brake loop (with a
//                     feed-forward from the model's own powertrain), until yaw rate, vy and speed
//                     settle; the result is the steady cornering state.
//   step-steer        speed held; the steering steps from 0 to steer_rad at step_time_s.
//   ramp-steer        speed held; the steering ramps from 0 at ramp_rate_radps to steer_rad, holds.
//   sine-sweep        speed held; steering sine_amplitude_rad sin(phase), the frequency rising
//                     linearly from sine_start_hz to sine_end_hz over the run (after step_time_s).
//   coast-down        from speed_mps in neutral with no throttle or brake until duration_s or
//                     stop_speed_mps.
//   straight-line-acceleration
//                     from standstill in first gear at throttle_pct, upshifting whenever the engine
//                     speed reaches upshift_rpm, for duration_s.
// Constant-speed manoeuvres start at speed_mps in the lowest gear whose engine speed there does not
// exceed upshift_rpm, with the throttle state at the feed-forward value.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "models/vehicle_params.h"
#include "sim/plant.h"
#include "sim/sim_config.h"

namespace chicane::sim {

enum class ManeuverType {
  kSteadyState,
  kStepSteer,
  kRampSteer,
  kSineSweep,
  kCoastDown,
  kStraightLineAcceleration,
};

/// "steady-state", "step-steer", "ramp-steer", "sine-sweep", "coast-down",
/// "straight-line-acceleration".
const char* ToString(ManeuverType t);
bool ParseManeuverType(const std::string& text, ManeuverType* out);

struct ManeuverOptions {
  ManeuverType type = ManeuverType::kSteadyState;
  /// Held speed of the cornering manoeuvres and start speed of the coast-down [m/s]. [0.5, 120].
  double speed_mps = 30.0;
  /// Road-wheel steering of steady-state, the step of step-steer, the end of ramp-steer [rad].
  /// [-0.5, 0.5] (the model clamps to steering_max_angle_rad).
  double steer_rad = 0.01;
  /// Simulated time [s]; NaN = the type's default: steady-state 60 (it stops once settled),
  /// step-steer 10, ramp-steer until the ramp ends plus 5, sine-sweep 30, coast-down 60,
  /// straight-line-acceleration 60. Domain (0, 3600].
  double duration_s = std::numeric_limits<double>::quiet_NaN();
  /// Step-steer: time of the step; sine-sweep: start of the sine [s]. [0, 3600].
  double step_time_s = 1.0;
  /// Ramp-steer rate [rad/s]. (0, 1].
  double ramp_rate_radps = 0.005;
  /// Sine-sweep amplitude [rad], (0, 0.5], and frequency range [Hz], 0 < start <= end <= 20.
  double sine_amplitude_rad = 0.01;
  double sine_start_hz = 0.1;
  double sine_end_hz = 3.0;
  /// Straight-line acceleration: throttle held [%], [0, 100] (default: the paper's 55 % limit),
  /// and the engine speed that triggers an upshift [rpm], (0, 20000].
  double throttle_pct = 55.0;
  double upshift_rpm = 6500.0;
  /// Coast-down ends early below this speed [m/s], [0, 100].
  double stop_speed_mps = 5.0;
  /// Speed-hold PI: closed-loop bandwidth [rad/s], (0, 20]; the proportional gain in % throttle
  /// per m/s is bandwidth * m / (dF/dthrottle) from the model's powertrain at the start, the
  /// integral zero at bandwidth / 4. Negative demand brakes at brake_kPa_per_pct.
  double speed_hold_bandwidth_radps = 2.0;
  double brake_kPa_per_pct = 20.0;  ///< (0, 1000]
  /// Steady-state is settled when, over the last settle_window_s, yaw rate and vy changed by less
  /// than settle_yaw_rate_tol_radps and settle_vy_tol_mps and the speed is within
  /// settle_speed_tol_mps of speed_mps.
  double settle_window_s = 1.0;             ///< [0.1, 60]
  double settle_yaw_rate_tol_radps = 1e-5;  ///< (0, 1]
  double settle_vy_tol_mps = 1e-5;          ///< (0, 1]
  double settle_speed_tol_mps = 0.01;       ///< (0, 10]
  /// Plant, integrator, sensors and controller rate (config/sim.yaml).
  SimConfig sim;
  /// Keep the time series (one row per controller step) in the result.
  bool record_series = true;

  bool IsValid(std::string* error) const;
  /// duration_s, or the type's default when it is NaN.
  double EffectiveDuration() const;
};

/// One row per controller step. Columns carry units (see SeriesCsvHeader()).
struct SeriesRow {
  double t_s;
  double x_m, y_m, yaw_rad, vx_mps, vy_mps, yaw_rate_radps;
  double steer_rad, throttle_pct, brake_front_kPa, brake_rear_kPa;  ///< actuator states
  double steer_cmd_rad, throttle_cmd_pct, brake_front_cmd_kPa, brake_rear_cmd_kPa;
  int gear;
  int shifting;
  double engine_speed_rpm;
  double specific_force_x_mps2, specific_force_y_mps2;
  double slip_angle_front_rad, slip_angle_rear_rad;
  double normal_load_front_N, normal_load_rear_N;
  double tyre_force_y_front_N, tyre_force_y_rear_N;
  /// Latest sensor samples (zero-order hold), noisy.
  double gnss_x_m, gnss_y_m, gnss_yaw_rad;
  double imu_yaw_rate_radps, imu_specific_force_x_mps2, imu_specific_force_y_mps2;
  double wheel_speed_fl_mps, wheel_speed_fr_mps, wheel_speed_rl_mps, wheel_speed_rr_mps;
  double steering_sensor_rad, engine_sensor_rpm;
};

struct ShiftEvent {
  double t_s;  ///< when the upshift was requested (the torque cut starts)
  int from_gear;
  int to_gear;
};

struct ManeuverResult {
  bool ok = false;
  std::string message;  ///< why it stopped, or what failed
  ManeuverType type = ManeuverType::kSteadyState;
  double simulated_s = 0.0;

  // The state at the end (for steady-state: the settled cornering state).
  bool settled = false;       ///< steady-state only
  double settle_time_s = std::numeric_limits<double>::quiet_NaN();
  double speed_mps = 0.0;             ///< |v_WB|
  double yaw_rate_radps = 0.0;
  double lateral_accel_mps2 = 0.0;    ///< specific force y at the CoG (accelerometer)
  double sideslip_rad = 0.0;          ///< atan2(vy, vx)
  double radius_m = std::numeric_limits<double>::infinity();  ///< |v| / r, signed like r
  double front_slip_rad = 0.0, rear_slip_rad = 0.0;
  double steer_rad = 0.0;             ///< actual road-wheel angle
  int gear = 0;

  // step-steer: time from the step to 90 % of the final yaw rate, peak yaw rate, overshoot.
  double yaw_rate_response_time_s = std::numeric_limits<double>::quiet_NaN();
  double yaw_rate_peak_radps = 0.0;
  double yaw_rate_overshoot_pct = 0.0;
  double lateral_accel_peak_mps2 = 0.0;  ///< largest |specific force y| over the run

  // coast-down: start and end speed, distance, and the least-squares slope of 1/v over t
  // (= k = rho cw A / (2 m) for drag alone).
  double initial_speed_mps = 0.0;
  double distance_m = 0.0;
  double inverse_speed_slope_per_m = 0.0;

  // straight-line acceleration.
  double time_to_100kmph_s = std::numeric_limits<double>::quiet_NaN();
  double time_to_200kmph_s = std::numeric_limits<double>::quiet_NaN();
  double top_speed_mps = 0.0;
  std::vector<ShiftEvent> shifts;

  IntegratorStats integrator_stats;
  std::int64_t skipped_sensor_samples = 0;
  std::vector<SeriesRow> series;
};

/// Runs the manoeuvre. Throws std::runtime_error for invalid options or vehicle (set-up); a
/// failure during the run comes back as ok = false with the message.
ManeuverResult RunManeuver(const models::VehicleParams& params, const ManeuverOptions& options);

/// The CSV header of SeriesRow (unit-suffixed names, comma-separated, no newline).
std::string SeriesCsvHeader();
/// Writes the series as CSV. Throws std::runtime_error if the file cannot be written.
void WriteSeriesCsv(const std::vector<SeriesRow>& series, const std::string& path);

}  // namespace chicane::sim
