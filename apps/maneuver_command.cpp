#include "apps/maneuver_command.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "models/vehicle_params.h"
#include "sim/maneuvers.h"
#include "sim/sim_config.h"

namespace chicane::apps {

namespace {

/// NaN and infinity have no JSON spelling: they print as null.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

int RunManeuverCommand(const ManeuverCommandOptions& in, std::ostream& out) {
  sim::ManeuverOptions o;
  if (!sim::ParseManeuverType(in.type, &o.type)) {
    throw std::runtime_error("maneuver: unknown type '" + in.type +
                             "' (steady-state, step-steer, ramp-steer, sine-sweep, coast-down, "
                             "straight-line-acceleration)");
  }
  const std::string vehicle_file = in.vehicle_file.empty() ? models::DefaultVehicleFile() : in.vehicle_file;
  models::VehicleParams params = models::LoadVehicleParams(vehicle_file);
  if (!in.tyre.empty()) {
    models::TyreModel m;
    if (!models::ParseTyreModel(in.tyre, &m)) throw std::runtime_error("maneuver: --tyre must be linear or pacejka");
    params.tyre_front.model = params.tyre_rear.model = m;
  }
  const std::string sim_file = in.sim_file.empty() ? sim::DefaultSimConfigFile() : in.sim_file;
  o.sim = sim::LoadSimConfig(sim_file);
  if (!in.integrator.empty() && !sim::ParseIntegratorType(in.integrator, &o.sim.plant.integrator.type))
    throw std::runtime_error("maneuver: --integrator must be arkode, cvode or rk4");
  if (in.seed >= 0) o.sim.plant.seed = static_cast<std::uint64_t>(in.seed);
  o.speed_mps = in.speed_mps;
  o.steer_rad = in.steer_rad;
  o.duration_s = in.duration_s;
  o.throttle_pct = in.throttle_pct;
  o.upshift_rpm = in.upshift_rpm;
  o.step_time_s = in.step_time_s;
  o.ramp_rate_radps = in.ramp_rate_radps;
  o.sine_amplitude_rad = in.sine_amplitude_rad;
  o.sine_start_hz = in.sine_start_hz;
  o.sine_end_hz = in.sine_end_hz;
  o.record_series = !in.log_file.empty();
  std::string error;
  if (!o.IsValid(&error)) throw std::runtime_error("maneuver: " + error);

  const auto start = std::chrono::steady_clock::now();
  const sim::ManeuverResult r = sim::RunManeuver(params, o);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!in.log_file.empty()) sim::WriteSeriesCsv(r.series, in.log_file);

  nlohmann::json j;
  j["maneuver"] = sim::ToString(r.type);
  j["status"] = r.ok ? "ok" : "failed";
  j["message"] = r.message;
  j["vehicle_file"] = vehicle_file;
  j["sim_file"] = sim_file;
  j["tyre_front"] = models::ToString(params.tyre_front.model);
  j["tyre_rear"] = models::ToString(params.tyre_rear.model);
  j["integrator"] = sim::ToString(o.sim.plant.integrator.type);
  j["seed"] = o.sim.plant.seed;
  j["simulated_s"] = r.simulated_s;
  j["speed_mps"] = Number(r.speed_mps);
  j["yaw_rate_radps"] = Number(r.yaw_rate_radps);
  j["lateral_accel_mps2"] = Number(r.lateral_accel_mps2);
  j["sideslip_rad"] = Number(r.sideslip_rad);
  j["radius_m"] = Number(r.radius_m);
  j["front_slip_rad"] = Number(r.front_slip_rad);
  j["rear_slip_rad"] = Number(r.rear_slip_rad);
  j["steer_rad"] = Number(r.steer_rad);
  j["gear"] = r.gear;
  j["distance_m"] = Number(r.distance_m);
  switch (r.type) {
    case sim::ManeuverType::kSteadyState:
      j["settled"] = r.settled;
      j["settle_time_s"] = Number(r.settle_time_s);
      break;
    case sim::ManeuverType::kStepSteer:
      j["yaw_rate_response_time_s"] = Number(r.yaw_rate_response_time_s);
      j["yaw_rate_peak_radps"] = Number(r.yaw_rate_peak_radps);
      j["yaw_rate_overshoot_pct"] = Number(r.yaw_rate_overshoot_pct);
      break;
    case sim::ManeuverType::kRampSteer:
    case sim::ManeuverType::kSineSweep:
      j["yaw_rate_peak_radps"] = Number(r.yaw_rate_peak_radps);
      j["lateral_accel_peak_mps2"] = Number(r.lateral_accel_peak_mps2);
      break;
    case sim::ManeuverType::kCoastDown:
      j["initial_speed_mps"] = Number(r.initial_speed_mps);
      j["inverse_speed_slope_per_m"] = Number(r.inverse_speed_slope_per_m);
      break;
    case sim::ManeuverType::kStraightLineAcceleration: {
      j["time_to_100kmph_s"] = Number(r.time_to_100kmph_s);
      j["time_to_200kmph_s"] = Number(r.time_to_200kmph_s);
      j["top_speed_mps"] = Number(r.top_speed_mps);
      nlohmann::json shifts = nlohmann::json::array();
      for (const sim::ShiftEvent& s : r.shifts)
        shifts.push_back({{"t_s", s.t_s}, {"from_gear", s.from_gear}, {"to_gear", s.to_gear}});
      j["shifts"] = shifts;
      break;
    }
  }
  if (!in.log_file.empty()) j["log_file"] = in.log_file;
  j["wall_time_s"] = wall_s;
  j["real_time_factor"] = wall_s > 0.0 ? r.simulated_s / wall_s : 0.0;
  j["integrator_rhs_evaluations"] = r.integrator_stats.rhs_evaluations;
  out << j.dump(2) << "\n";
  return r.ok ? 0 : 2;
}

}  // namespace chicane::apps
