#include "sim/plant.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chicane::sim {

namespace {

constexpr double kTimeEps = 1e-9;  // [s] events closer than this are simultaneous

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

std::size_t DelayCapacity(double dead_time_s, double min_period_s) {
  return static_cast<std::size_t>(std::ceil(dead_time_s / min_period_s)) + 2;
}

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

}  // namespace

const char* ToString(PlantCode c) {
  switch (c) {
    case PlantCode::kOk: return "ok";
    case PlantCode::kCommandBufferFull: return "command_buffer_full";
    case PlantCode::kIntegratorFailed: return "integrator_failed";
    case PlantCode::kInvalidArgument: return "invalid_argument";
  }
  return "unknown";
}

bool PlantOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  std::string e;
  if (!integrator.IsValid(&e)) return fail("integrator." + e);
  if (!InRange(steering_dead_time_s, 0.0, 1.0)) return fail("steering_dead_time_s: outside [0, 1]");
  if (!InRange(brake_dead_time_s, 0.0, 1.0)) return fail("brake_dead_time_s: outside [0, 1]");
  if (!InRange(min_command_period_s, 1e-4, 1.0)) return fail("min_command_period_s: outside [1e-4, 1]");
  struct Check {
    const char* name;
    double value, lo, hi;
  };
  const Check checks[] = {
      {"gnss.rate_hz", gnss.rate_hz, 0.0, 1000.0},
      {"gnss.position_sigma_m", gnss.position_sigma_m, 0.0, 100.0},
      {"gnss.yaw_sigma_rad", gnss.yaw_sigma_rad, 0.0, 1.0},
      {"imu.rate_hz", imu.rate_hz, 0.0, 1000.0},
      {"imu.yaw_rate_sigma_radps", imu.yaw_rate_sigma_radps, 0.0, 1.0},
      {"imu.specific_force_sigma_mps2", imu.specific_force_sigma_mps2, 0.0, 100.0},
      {"wheel_speed.rate_hz", wheel_speed.rate_hz, 0.0, 1000.0},
      {"wheel_speed.sigma_mps", wheel_speed.sigma_mps, 0.0, 100.0},
      {"steering_sensor.rate_hz", steering_sensor.rate_hz, 0.0, 1000.0},
      {"steering_sensor.sigma_rad", steering_sensor.sigma_rad, 0.0, 1.0},
      {"engine_sensor.rate_hz", engine_sensor.rate_hz, 0.0, 1000.0},
      {"engine_sensor.speed_sigma_rpm", engine_sensor.speed_sigma_rpm, 0.0, 1000.0},
  };
  for (const Check& c : checks) {
    if (!InRange(c.value, c.lo, c.hi)) {
      return fail(std::string(c.name) + ": outside [" + std::to_string(c.lo) + ", " + std::to_string(c.hi) + "]");
    }
  }
  return true;
}

bool Plant::SensorClock::Due(double t, std::int64_t* skipped) {
  if (period_s <= 0.0) return false;
  if (t + kTimeEps < t0_s + static_cast<double>(next_index) * period_s) return false;
  // Move past every sample time up to t; all but the last were skipped.
  const auto last = static_cast<std::int64_t>(std::floor((t + kTimeEps - t0_s) / period_s));
  *skipped += std::max<std::int64_t>(0, last - next_index);
  next_index = last + 1;
  return true;
}

Plant::Plant(const models::VehicleParams& params, const PlantOptions& options)
    : params_(params),
      options_(options),
      steer_line_(DelayCapacity(options.steering_dead_time_s, std::max(options.min_command_period_s, 1e-4))),
      brake_line_(DelayCapacity(options.brake_dead_time_s, std::max(options.min_command_period_s, 1e-4))) {
  std::string error;
  if (!options.IsValid(&error)) throw std::runtime_error("sim::PlantOptions: " + error);
  integrator_ = MakeIntegrator(params, options.integrator);
  auto period = [](double rate_hz) { return rate_hz > 0.0 ? 1.0 / rate_hz : 0.0; };
  gnss_clock_.period_s = period(options.gnss.rate_hz);
  imu_clock_.period_s = period(options.imu.rate_hz);
  wheel_clock_.period_s = period(options.wheel_speed.rate_hz);
  steer_clock_.period_s = period(options.steering_sensor.rate_hz);
  engine_clock_.period_s = period(options.engine_sensor.rate_hz);
  Reset(models::StateVector<double>::Zero(), 1, 0.0);
}

Plant::~Plant() = default;

void Plant::Reset(const models::StateVector<double>& x0, int gear, double t0_s) noexcept {
  x_ = x0;
  t_ = t0_s;
  t_last_command_ = t0_s;
  have_command_ = false;
  u_ = models::Input<double>{};
  u_.steer_cmd_rad = x0[models::kSteer];
  u_.throttle_cmd_pct = x0[models::kThrottle];
  u_.brake_front_cmd_kPa = x0[models::kBrakeFront];
  u_.brake_rear_cmd_kPa = x0[models::kBrakeRear];
  gear = std::clamp(gear, 0, params_.num_gears());
  gearbox_ = models::GearboxState{};
  gearbox_.engaged_gear = gearbox_.target_gear = gear;
  u_.gear = gear;
  u_.torque_cut = false;
  steer_line_.clear();
  brake_line_.clear();
  for (SensorClock* c : {&gnss_clock_, &imu_clock_, &wheel_clock_, &steer_clock_, &engine_clock_}) {
    c->t0_s = t0_s;
    c->next_index = 0;
  }
  skipped_samples_ = 0;
  rng_.seed(options_.seed);
  normal_.reset();
}

PlantStatus Plant::SetCommand(const ActuatorCommand& cmd) noexcept {
  PlantStatus status;
  if (!(std::isfinite(cmd.steer_cmd_rad) && std::isfinite(cmd.throttle_cmd_pct) &&
        std::isfinite(cmd.brake_front_cmd_kPa) && std::isfinite(cmd.brake_rear_cmd_kPa))) {
    status.code = PlantCode::kInvalidArgument;
    status.message = "SetCommand: non-finite command";
    return status;
  }
  // Gearbox: advance by the time since the previous command, then honour the request.
  const double since = have_command_ ? t_ - t_last_command_ : 0.0;
  models::UpdateGearbox(params_, cmd.gear_request, since, &gearbox_);
  t_last_command_ = t_;
  have_command_ = true;
  u_.gear = gearbox_.engaged_gear;
  u_.torque_cut = gearbox_.shifting();
  u_.throttle_cmd_pct = cmd.throttle_cmd_pct;

  auto queue = [&](DelayLine* line, Pending p) {
    if (line->full()) {
      // Apply the oldest early rather than lose the newest.
      const Pending& old = line->front();
      if (line == &steer_line_) {
        u_.steer_cmd_rad = old.a;
      } else {
        u_.brake_front_cmd_kPa = old.a;
        u_.brake_rear_cmd_kPa = old.b;
      }
      line->pop();
      status.code = PlantCode::kCommandBufferFull;
      status.message = "SetCommand: commands more frequent than min_command_period_s";
    }
    line->push(p);
  };
  queue(&steer_line_, {t_ + options_.steering_dead_time_s, cmd.steer_cmd_rad, 0.0});
  queue(&brake_line_, {t_ + options_.brake_dead_time_s, cmd.brake_front_cmd_kPa, cmd.brake_rear_cmd_kPa});
  ApplyDue(t_);
  return status;
}

void Plant::ApplyDue(double t) noexcept {
  while (!steer_line_.empty() && steer_line_.front().t_effective_s <= t + kTimeEps) {
    u_.steer_cmd_rad = steer_line_.front().a;
    steer_line_.pop();
  }
  while (!brake_line_.empty() && brake_line_.front().t_effective_s <= t + kTimeEps) {
    u_.brake_front_cmd_kPa = brake_line_.front().a;
    u_.brake_rear_cmd_kPa = brake_line_.front().b;
    brake_line_.pop();
  }
}

PlantStatus Plant::AdvanceTo(double t_end_s, PlantStepResult* out) noexcept {
  PlantStatus status;
  if (!std::isfinite(t_end_s) || t_end_s < t_ - kTimeEps) {
    status.code = PlantCode::kInvalidArgument;
    status.message = "AdvanceTo: end time not finite or before the current time";
    return status;
  }
  while (t_ < t_end_s - kTimeEps) {
    double t_next = t_end_s;
    if (!steer_line_.empty()) t_next = std::min(t_next, steer_line_.front().t_effective_s);
    if (!brake_line_.empty()) t_next = std::min(t_next, brake_line_.front().t_effective_s);
    if (t_next > t_ + kTimeEps) {
      const StepStatus s = integrator_->Advance(t_, t_next - t_, u_, road_, &x_);
      if (!s.ok()) {
        status.code = PlantCode::kIntegratorFailed;
        status.integrator = s;
        status.message = s.message;
        return status;
      }
    }
    t_ = t_next;
    ApplyDue(t_);
  }
  t_ = std::max(t_, t_end_s);
  if (out != nullptr) {
    out->t_s = t_;
    out->state = x_;
    out->applied_input = u_;
    models::StateVector<double> xdot;
    models::ComputeStateDerivative(params_, x_, u_, road_, &xdot, &out->outputs);
    SampleSensors(out->outputs, &out->sensors);
  }
  return status;
}

PlantStatus Plant::Step(double dt_s, const ActuatorCommand& cmd, PlantStepResult* out) noexcept {
  const PlantStatus s = SetCommand(cmd);
  if (s.code == PlantCode::kInvalidArgument) return s;
  const PlantStatus a = Advance(dt_s, out);
  return a.ok() ? s : a;
}

double Plant::Noise(double sigma) noexcept { return sigma > 0.0 ? sigma * normal_(rng_) : 0.0; }

void Plant::SampleSensors(const models::ModelOutputs<double>& y, SensorSamples* s) noexcept {
  *s = SensorSamples{};
  // Fixed order of draws: GNSS, IMU, wheel speeds, steering, engine.
  if (gnss_clock_.Due(t_, &skipped_samples_)) {
    s->has_gnss = true;
    s->gnss.t_s = t_;
    s->gnss.x_m = x_[models::kX] + Noise(options_.gnss.position_sigma_m);
    s->gnss.y_m = x_[models::kY] + Noise(options_.gnss.position_sigma_m);
    s->gnss.yaw_rad = WrapAngle(x_[models::kPsi] + Noise(options_.gnss.yaw_sigma_rad));
  }
  if (imu_clock_.Due(t_, &skipped_samples_)) {
    s->has_imu = true;
    s->imu.t_s = t_;
    s->imu.yaw_rate_radps = x_[models::kYawRate] + Noise(options_.imu.yaw_rate_sigma_radps);
    s->imu.specific_force_x_mps2 = y.specific_force_x_mps2 + Noise(options_.imu.specific_force_sigma_mps2);
    s->imu.specific_force_y_mps2 = y.specific_force_y_mps2 + Noise(options_.imu.specific_force_sigma_mps2);
  }
  if (wheel_clock_.Due(t_, &skipped_samples_)) {
    // Rigid-body velocity of each wheel centre, projected on the wheel's heading.
    const double vx = x_[models::kVx], vy = x_[models::kVy], r = x_[models::kYawRate];
    const double delta = x_[models::kSteer];
    const double half_track = 0.5 * params_.track_width_m;
    const double lf = params_.cg_to_front_axle_m;
    const double cd = std::cos(delta), sd = std::sin(delta);
    auto front = [&](double y_side) { return (vx - r * y_side) * cd + (vy + r * lf) * sd; };
    const double sigma = options_.wheel_speed.sigma_mps;
    s->has_wheel_speed = true;
    s->wheel_speed.t_s = t_;
    s->wheel_speed.fl_mps = front(half_track) + Noise(sigma);
    s->wheel_speed.fr_mps = front(-half_track) + Noise(sigma);
    s->wheel_speed.rl_mps = (vx - r * half_track) + Noise(sigma);
    s->wheel_speed.rr_mps = (vx + r * half_track) + Noise(sigma);
  }
  if (steer_clock_.Due(t_, &skipped_samples_)) {
    s->has_steering = true;
    s->steering.t_s = t_;
    s->steering.angle_rad = x_[models::kSteer] + Noise(options_.steering_sensor.sigma_rad);
  }
  if (engine_clock_.Due(t_, &skipped_samples_)) {
    s->has_engine = true;
    s->engine.t_s = t_;
    s->engine.speed_rpm = y.engine_speed_rpm + Noise(options_.engine_sensor.speed_sigma_rpm);
    s->engine.gear = gearbox_.engaged_gear;
    s->engine.shifting = gearbox_.shifting();
  }
}

}  // namespace chicane::sim
