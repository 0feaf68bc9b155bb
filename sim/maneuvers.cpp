#include "sim/maneuvers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "models/powertrain.h"
#include "models/single_track.h"
#include "sim/scheduler.h"

namespace chicane::sim {

namespace {

using models::StateVector;

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

bool HoldsSpeed(ManeuverType t) {
  return t == ManeuverType::kSteadyState || t == ManeuverType::kStepSteer || t == ManeuverType::kRampSteer ||
         t == ManeuverType::kSineSweep;
}

/// Lowest gear whose engine speed at v does not exceed upshift_rpm (top gear otherwise).
int GearForSpeed(const models::VehicleParams& p, double v_mps, double upshift_rpm) {
  for (int g = 1; g <= p.num_gears(); ++g)
    if (models::EngineSpeedRpm(p, v_mps, g) <= upshift_rpm) return g;
  return p.num_gears();
}

/// The rear-wheel force at zero and full throttle in `gear` at vx, from the model's powertrain.
/// The model's force is affine in the throttle, so these two give the throttle for any force.
struct ThrottleMap {
  double f0_N = 0.0, f100_N = 0.0;
  ThrottleMap(const models::VehicleParams& p, double vx, int gear) {
    f0_N = models::ComputePowertrain(p, vx, 0.0, gear, false).wheel_force_N;
    f100_N = models::ComputePowertrain(p, vx, 100.0, gear, false).wheel_force_N;
  }
  double slope_N_per_pct() const { return (f100_N - f0_N) / 100.0; }
  double ThrottleFor(double force_N) const {
    const double s = slope_N_per_pct();
    return s > 0.0 ? (force_N - f0_N) / s : 0.0;
  }
};

/// Fixed-capacity history for the settle test (preallocated).
class Window {
 public:
  explicit Window(std::size_t n) : r_(n, 0.0), vy_(n, 0.0) {}
  /// Pushes a sample; returns true once the window is full, with the oldest values.
  bool Push(double r, double vy, double* r_old, double* vy_old) {
    const std::size_t n = r_.size();
    const bool full = count_ >= n;
    *r_old = r_[head_];
    *vy_old = vy_[head_];
    r_[head_] = r;
    vy_[head_] = vy;
    head_ = (head_ + 1) % n;
    ++count_;
    return full;
  }

 private:
  std::vector<double> r_, vy_;
  std::size_t head_ = 0, count_ = 0;
};

double CrossingTime(const std::vector<SeriesRow>& s, double v_mps) {
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i - 1].vx_mps < v_mps && s[i].vx_mps >= v_mps) {
      const double f = (v_mps - s[i - 1].vx_mps) / (s[i].vx_mps - s[i - 1].vx_mps);
      return s[i - 1].t_s + f * (s[i].t_s - s[i - 1].t_s);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

const char* ToString(ManeuverType t) {
  switch (t) {
    case ManeuverType::kSteadyState: return "steady-state";
    case ManeuverType::kStepSteer: return "step-steer";
    case ManeuverType::kRampSteer: return "ramp-steer";
    case ManeuverType::kSineSweep: return "sine-sweep";
    case ManeuverType::kCoastDown: return "coast-down";
    case ManeuverType::kStraightLineAcceleration: return "straight-line-acceleration";
  }
  return "unknown";
}

bool ParseManeuverType(const std::string& text, ManeuverType* out) {
  for (ManeuverType t : {ManeuverType::kSteadyState, ManeuverType::kStepSteer, ManeuverType::kRampSteer,
                         ManeuverType::kSineSweep, ManeuverType::kCoastDown, ManeuverType::kStraightLineAcceleration}) {
    if (text == ToString(t)) {
      *out = t;
      return true;
    }
  }
  return false;
}

double ManeuverOptions::EffectiveDuration() const {
  if (!std::isnan(duration_s)) return duration_s;
  switch (type) {
    case ManeuverType::kSteadyState: return 60.0;
    case ManeuverType::kStepSteer: return 10.0;
    case ManeuverType::kRampSteer: return step_time_s + std::abs(steer_rad) / ramp_rate_radps + 5.0;
    case ManeuverType::kSineSweep: return 30.0;
    case ManeuverType::kCoastDown: return 60.0;
    case ManeuverType::kStraightLineAcceleration: return 60.0;
  }
  return 60.0;
}

bool ManeuverOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!InRange(speed_mps, 0.5, 120.0)) return fail("speed_mps: outside [0.5, 120]");
  if (!InRange(steer_rad, -0.5, 0.5)) return fail("steer_rad: outside [-0.5, 0.5]");
  if (!std::isnan(duration_s) && !(InRange(duration_s, 0.0, 3600.0) && duration_s > 0.0))
    return fail("duration_s: outside (0, 3600]");
  if (!InRange(step_time_s, 0.0, 3600.0)) return fail("step_time_s: outside [0, 3600]");
  if (!(InRange(ramp_rate_radps, 0.0, 1.0) && ramp_rate_radps > 0.0)) return fail("ramp_rate_radps: outside (0, 1]");
  if (!(InRange(sine_amplitude_rad, 0.0, 0.5) && sine_amplitude_rad > 0.0))
    return fail("sine_amplitude_rad: outside (0, 0.5]");
  if (!(InRange(sine_start_hz, 0.0, 20.0) && sine_start_hz > 0.0)) return fail("sine_start_hz: outside (0, 20]");
  if (!(InRange(sine_end_hz, sine_start_hz, 20.0))) return fail("sine_end_hz: outside [sine_start_hz, 20]");
  if (!InRange(throttle_pct, 0.0, 100.0)) return fail("throttle_pct: outside [0, 100]");
  if (!(InRange(upshift_rpm, 0.0, 20000.0) && upshift_rpm > 0.0)) return fail("upshift_rpm: outside (0, 20000]");
  if (!InRange(stop_speed_mps, 0.0, 100.0)) return fail("stop_speed_mps: outside [0, 100]");
  if (!(InRange(speed_hold_bandwidth_radps, 0.0, 20.0) && speed_hold_bandwidth_radps > 0.0))
    return fail("speed_hold_bandwidth_radps: outside (0, 20]");
  if (!(InRange(brake_kPa_per_pct, 0.0, 1000.0) && brake_kPa_per_pct > 0.0))
    return fail("brake_kPa_per_pct: outside (0, 1000]");
  if (!InRange(settle_window_s, 0.1, 60.0)) return fail("settle_window_s: outside [0.1, 60]");
  if (!(InRange(settle_yaw_rate_tol_radps, 0.0, 1.0) && settle_yaw_rate_tol_radps > 0.0))
    return fail("settle_yaw_rate_tol_radps: outside (0, 1]");
  if (!(InRange(settle_vy_tol_mps, 0.0, 1.0) && settle_vy_tol_mps > 0.0)) return fail("settle_vy_tol_mps: outside (0, 1]");
  if (!(InRange(settle_speed_tol_mps, 0.0, 10.0) && settle_speed_tol_mps > 0.0))
    return fail("settle_speed_tol_mps: outside (0, 10]");
  std::string e;
  if (!sim.IsValid(&e)) return fail("sim." + e);
  return true;
}

ManeuverResult RunManeuver(const models::VehicleParams& params, const ManeuverOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::runtime_error("sim::ManeuverOptions: " + error);
  if (!params.IsValid(&error)) throw std::runtime_error("sim::RunManeuver: vehicle " + params.source_file + ": " + error);

  const double dt = o.sim.controller_period_s();
  const double duration = o.EffectiveDuration();
  const ManeuverType type = o.type;
  Plant plant(params, o.sim.plant);

  // Initial state, gear and the speed-hold gains.
  StateVector<double> x0 = StateVector<double>::Zero();
  int gear = 1;
  double kp = 0.0, ki = 0.0;
  if (HoldsSpeed(type)) {
    x0[models::kVx] = o.speed_mps;
    gear = GearForSpeed(params, o.speed_mps, o.upshift_rpm);
    const ThrottleMap map(params, o.speed_mps, gear);
    models::ModelOutputs<double> y0;
    StateVector<double> xdot;
    models::Input<double> u0;
    u0.gear = gear;
    models::ComputeStateDerivative(params, x0, u0, models::Road<double>{}, &xdot, &y0);
    x0[models::kThrottle] = std::clamp(map.ThrottleFor(y0.drag_force_N + y0.rolling_resistance_N), 0.0, 100.0);
    kp = map.slope_N_per_pct() > 0.0 ? o.speed_hold_bandwidth_radps * params.mass_kg / map.slope_N_per_pct() : 0.0;
    ki = kp * o.speed_hold_bandwidth_radps / 4.0;
  } else if (type == ManeuverType::kCoastDown) {
    x0[models::kVx] = o.speed_mps;
    gear = 0;
  }
  plant.Reset(x0, gear, 0.0);

  ManeuverResult result;
  result.type = type;
  result.initial_speed_mps = x0[models::kVx];
  std::vector<SeriesRow>& series = result.series;
  series.reserve(static_cast<std::size_t>(std::ceil(duration / dt)) + 2);
  result.shifts.reserve(static_cast<std::size_t>(params.num_gears()) + 1);

  PlantStepResult last;
  PlantStatus plant_status;
  SensorSamples held;  // latest sample of each sensor (zero-order hold)
  ActuatorCommand cmd;
  cmd.gear_request = gear;
  cmd.throttle_cmd_pct = x0[models::kThrottle];
  double speed_integral = 0.0;
  Window window(static_cast<std::size_t>(std::max(1.0, std::round(o.settle_window_s / dt))));
  std::string stop_message;

  Scheduler scheduler;
  scheduler.SetAdvance([&](double t) {
    plant_status = plant.AdvanceTo(t, &last);
    if (!plant_status.ok() && plant_status.code != PlantCode::kCommandBufferFull) return false;
    const SensorSamples& s = last.sensors;
    if (s.has_gnss) held.gnss = s.gnss;
    if (s.has_imu) held.imu = s.imu;
    if (s.has_wheel_speed) held.wheel_speed = s.wheel_speed;
    if (s.has_steering) held.steering = s.steering;
    if (s.has_engine) held.engine = s.engine;
    return true;
  });
  // Sensors: they are sampled by the plant's advance; registering their periods makes the plant
  // stop at every sample time.
  const PlantOptions& po = o.sim.plant;
  const double rates[] = {po.gnss.rate_hz, po.imu.rate_hz, po.wheel_speed.rate_hz, po.steering_sensor.rate_hz,
                          po.engine_sensor.rate_hz};
  const char* names[] = {"gnss", "imu", "wheel_speed", "steering_sensor", "engine_sensor"};
  for (int i = 0; i < 5; ++i)
    if (rates[i] > 0.0) scheduler.Add(names[i], 1.0 / rates[i], [](double) { return true; });

  scheduler.Add("maneuver_driver", dt, [&](double t) {
    const StateVector<double>& x = last.state;
    const models::ModelOutputs<double>& y = last.outputs;
    const double vx = x[models::kVx];

    // Steering.
    double steer = 0.0;
    switch (type) {
      case ManeuverType::kSteadyState: steer = o.steer_rad; break;
      case ManeuverType::kStepSteer: steer = t + 1e-9 >= o.step_time_s ? o.steer_rad : 0.0; break;
      case ManeuverType::kRampSteer: {
        const double mag = std::min(std::abs(o.steer_rad), o.ramp_rate_radps * std::max(0.0, t - o.step_time_s));
        steer = std::copysign(mag, o.steer_rad);
        break;
      }
      case ManeuverType::kSineSweep: {
        const double tau = t - o.step_time_s;
        const double span = std::max(duration - o.step_time_s, dt);
        if (tau > 0.0) {
          const double phase = 2.0 * M_PI * (o.sine_start_hz * tau + 0.5 * (o.sine_end_hz - o.sine_start_hz) * tau * tau / span);
          steer = o.sine_amplitude_rad * std::sin(phase);
        }
        break;
      }
      default: steer = 0.0;
    }
    cmd.steer_cmd_rad = steer;

    // Longitudinal.
    if (HoldsSpeed(type)) {
      const ThrottleMap map(params, vx, plant.gearbox().engaged_gear);
      const double ff = map.ThrottleFor(y.drag_force_N + y.rolling_resistance_N);
      const double e = o.speed_mps - vx;
      // PI with conditional integration: the integral grows only while the output is not
      // saturated in the direction of the error (anti-windup).
      const double trial = ff + kp * e + ki * (speed_integral + e * dt);
      const bool saturated = (trial > 100.0 && e > 0.0) || (trial < -100.0 && e < 0.0);
      if (!saturated) speed_integral += e * dt;
      const double u = std::clamp(ff + kp * e + ki * speed_integral, -100.0, 100.0);
      cmd.throttle_cmd_pct = std::max(u, 0.0);
      const double brake = u < 0.0 ? -u * o.brake_kPa_per_pct : 0.0;
      cmd.brake_front_cmd_kPa = cmd.brake_rear_cmd_kPa = brake;
    } else if (type == ManeuverType::kCoastDown) {
      cmd.throttle_cmd_pct = 0.0;
      cmd.brake_front_cmd_kPa = cmd.brake_rear_cmd_kPa = 0.0;
      cmd.gear_request = 0;
    } else {  // straight-line acceleration
      cmd.throttle_cmd_pct = o.throttle_pct;
      cmd.brake_front_cmd_kPa = cmd.brake_rear_cmd_kPa = 0.0;
      const models::GearboxState& gb = plant.gearbox();
      if (!gb.shifting() && cmd.gear_request == gb.engaged_gear && gb.engaged_gear < params.num_gears() &&
          y.engine_speed_rpm >= o.upshift_rpm) {
        cmd.gear_request = gb.engaged_gear + 1;
        result.shifts.push_back({t, gb.engaged_gear, cmd.gear_request});
      }
    }

    // Log the state at t with the command about to be applied.
    if (series.size() < series.capacity()) {
      SeriesRow row{};
      row.t_s = t;
      row.x_m = x[models::kX];
      row.y_m = x[models::kY];
      row.yaw_rad = x[models::kPsi];
      row.vx_mps = vx;
      row.vy_mps = x[models::kVy];
      row.yaw_rate_radps = x[models::kYawRate];
      row.steer_rad = x[models::kSteer];
      row.throttle_pct = x[models::kThrottle];
      row.brake_front_kPa = x[models::kBrakeFront];
      row.brake_rear_kPa = x[models::kBrakeRear];
      row.steer_cmd_rad = cmd.steer_cmd_rad;
      row.throttle_cmd_pct = cmd.throttle_cmd_pct;
      row.brake_front_cmd_kPa = cmd.brake_front_cmd_kPa;
      row.brake_rear_cmd_kPa = cmd.brake_rear_cmd_kPa;
      row.gear = plant.gearbox().engaged_gear;
      row.shifting = plant.gearbox().shifting() ? 1 : 0;
      row.engine_speed_rpm = y.engine_speed_rpm;
      row.specific_force_x_mps2 = y.specific_force_x_mps2;
      row.specific_force_y_mps2 = y.specific_force_y_mps2;
      row.slip_angle_front_rad = y.slip_angle_front_rad;
      row.slip_angle_rear_rad = y.slip_angle_rear_rad;
      row.normal_load_front_N = y.normal_load_front_N;
      row.normal_load_rear_N = y.normal_load_rear_N;
      row.tyre_force_y_front_N = y.tyre_force_y_front_N;
      row.tyre_force_y_rear_N = y.tyre_force_y_rear_N;
      row.gnss_x_m = held.gnss.x_m;
      row.gnss_y_m = held.gnss.y_m;
      row.gnss_yaw_rad = held.gnss.yaw_rad;
      row.imu_yaw_rate_radps = held.imu.yaw_rate_radps;
      row.imu_specific_force_x_mps2 = held.imu.specific_force_x_mps2;
      row.imu_specific_force_y_mps2 = held.imu.specific_force_y_mps2;
      row.wheel_speed_fl_mps = held.wheel_speed.fl_mps;
      row.wheel_speed_fr_mps = held.wheel_speed.fr_mps;
      row.wheel_speed_rl_mps = held.wheel_speed.rl_mps;
      row.wheel_speed_rr_mps = held.wheel_speed.rr_mps;
      row.steering_sensor_rad = held.steering.angle_rad;
      row.engine_sensor_rpm = held.engine.speed_rpm;
      series.push_back(row);
    }

    // Stop conditions.
    if (type == ManeuverType::kSteadyState) {
      double r_old = 0.0, vy_old = 0.0;
      const bool full = window.Push(x[models::kYawRate], x[models::kVy], &r_old, &vy_old);
      if (full && std::abs(x[models::kYawRate] - r_old) < o.settle_yaw_rate_tol_radps &&
          std::abs(x[models::kVy] - vy_old) < o.settle_vy_tol_mps && std::abs(vx - o.speed_mps) < o.settle_speed_tol_mps) {
        result.settled = true;
        result.settle_time_s = t;
        return false;
      }
    }
    if (type == ManeuverType::kCoastDown && vx < o.stop_speed_mps) {
      stop_message = "coast-down reached stop_speed_mps";
      return false;
    }
    const PlantStatus s = plant.SetCommand(cmd);
    if (!s.ok()) {
      plant_status = s;
      return false;
    }
    return true;
  });

  scheduler.Reset(0.0);
  const Scheduler::RunSummary run = scheduler.RunUntil(duration);
  result.simulated_s = run.t_s;
  result.integrator_stats = plant.integrator().stats();
  result.skipped_sensor_samples = plant.skipped_sensor_samples();

  const bool plant_failed = !plant_status.ok() && plant_status.code != PlantCode::kCommandBufferFull;
  if (plant_failed) {
    result.ok = false;
    result.message = std::string("plant: ") + ToString(plant_status.code) + ": " + plant_status.message;
  } else {
    result.ok = true;
    if (type == ManeuverType::kSteadyState) {
      result.message = result.settled ? "settled" : "not settled within duration_s";
    } else if (!stop_message.empty()) {
      result.message = stop_message;
    } else {
      result.message = "reached duration_s";
    }
  }

  // The end state.
  const StateVector<double>& x = last.state;
  const double vx = x[models::kVx], vy = x[models::kVy], r = x[models::kYawRate];
  result.speed_mps = std::hypot(vx, vy);
  result.yaw_rate_radps = r;
  result.lateral_accel_mps2 = last.outputs.specific_force_y_mps2;
  result.sideslip_rad = std::atan2(vy, vx);
  result.radius_m = r != 0.0 ? result.speed_mps / r : std::numeric_limits<double>::infinity();
  result.front_slip_rad = last.outputs.slip_angle_front_rad;
  result.rear_slip_rad = last.outputs.slip_angle_rear_rad;
  result.steer_rad = x[models::kSteer];
  result.gear = plant.gearbox().engaged_gear;

  // Metrics over the series.
  double n = 0.0, st = 0.0, sw = 0.0, stt = 0.0, stw = 0.0;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const SeriesRow& row = series[i];
    result.top_speed_mps = std::max(result.top_speed_mps, row.vx_mps);
    result.lateral_accel_peak_mps2 = std::max(result.lateral_accel_peak_mps2, std::abs(row.specific_force_y_mps2));
    if (std::abs(row.yaw_rate_radps) > std::abs(result.yaw_rate_peak_radps)) result.yaw_rate_peak_radps = row.yaw_rate_radps;
    if (i > 0) result.distance_m += 0.5 * (row.vx_mps + series[i - 1].vx_mps) * (row.t_s - series[i - 1].t_s);
    if (row.vx_mps > 0.0) {
      const double w = 1.0 / row.vx_mps;
      n += 1.0;
      st += row.t_s;
      sw += w;
      stt += row.t_s * row.t_s;
      stw += row.t_s * w;
    }
  }
  result.top_speed_mps = std::max(result.top_speed_mps, vx);
  if (type == ManeuverType::kCoastDown && n >= 2.0) {
    result.inverse_speed_slope_per_m = (n * stw - st * sw) / (n * stt - st * st);
  }
  if (type == ManeuverType::kStraightLineAcceleration) {
    result.time_to_100kmph_s = CrossingTime(series, 100.0 / 3.6);
    result.time_to_200kmph_s = CrossingTime(series, 200.0 / 3.6);
  }
  if (type == ManeuverType::kStepSteer && r != 0.0) {
    for (const SeriesRow& row : series) {
      if (row.t_s + 1e-9 >= o.step_time_s && row.yaw_rate_radps / r >= 0.9) {
        result.yaw_rate_response_time_s = row.t_s - o.step_time_s;
        break;
      }
    }
    result.yaw_rate_overshoot_pct = std::max(0.0, 100.0 * (result.yaw_rate_peak_radps / r - 1.0));
  }
  if (!o.record_series) {
    series.clear();
    series.shrink_to_fit();
  }
  return result;
}

std::string SeriesCsvHeader() {
  return "t_s,x_m,y_m,yaw_rad,vx_mps,vy_mps,yaw_rate_radps,steer_rad,throttle_pct,brake_front_kPa,brake_rear_kPa,"
         "steer_cmd_rad,throttle_cmd_pct,brake_front_cmd_kPa,brake_rear_cmd_kPa,gear,shifting,engine_speed_rpm,"
         "specific_force_x_mps2,specific_force_y_mps2,slip_angle_front_rad,slip_angle_rear_rad,"
         "normal_load_front_N,normal_load_rear_N,tyre_force_y_front_N,tyre_force_y_rear_N,"
         "gnss_x_m,gnss_y_m,gnss_yaw_rad,imu_yaw_rate_radps,imu_specific_force_x_mps2,imu_specific_force_y_mps2,"
         "wheel_speed_fl_mps,wheel_speed_fr_mps,wheel_speed_rl_mps,wheel_speed_rr_mps,steering_sensor_rad,"
         "engine_sensor_rpm";
}

void WriteSeriesCsv(const std::vector<SeriesRow>& series, const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  std::fprintf(f.get(), "%s\n", SeriesCsvHeader().c_str());
  for (const SeriesRow& r : series) {
    std::fprintf(f.get(),
                 "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,"
                 "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                 r.t_s, r.x_m, r.y_m, r.yaw_rad, r.vx_mps, r.vy_mps, r.yaw_rate_radps, r.steer_rad, r.throttle_pct,
                 r.brake_front_kPa, r.brake_rear_kPa, r.steer_cmd_rad, r.throttle_cmd_pct, r.brake_front_cmd_kPa,
                 r.brake_rear_cmd_kPa, r.gear, r.shifting, r.engine_speed_rpm, r.specific_force_x_mps2,
                 r.specific_force_y_mps2, r.slip_angle_front_rad, r.slip_angle_rear_rad, r.normal_load_front_N,
                 r.normal_load_rear_N, r.tyre_force_y_front_N, r.tyre_force_y_rear_N, r.gnss_x_m, r.gnss_y_m,
                 r.gnss_yaw_rad, r.imu_yaw_rate_radps, r.imu_specific_force_x_mps2, r.imu_specific_force_y_mps2,
                 r.wheel_speed_fl_mps, r.wheel_speed_fr_mps, r.wheel_speed_rl_mps, r.wheel_speed_rr_mps,
                 r.steering_sensor_rad, r.engine_sensor_rpm);
  }
  if (std::ferror(f.get())) throw std::runtime_error(path + ": write failed");
}

}  // namespace chicane::sim
