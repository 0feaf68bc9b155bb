#pragma once
// `chicane maneuver <type>`: runs one open-loop manoeuvre (sim/maneuvers.h) and prints its result
// as JSON on stdout. CLI parsing lives in main.cpp; this is the work.

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>

namespace chicane::apps {

struct ManeuverCommandOptions {
  std::string type = "steady-state";  ///< see sim::ParseManeuverType
  double speed_mps = 30.0;
  double steer_rad = 0.01;            ///< road-wheel angle
  std::string tyre;                   ///< "" = as in the vehicle file; "linear" | "pacejka" for both axles
  std::string vehicle_file;           ///< "" = models::DefaultVehicleFile()
  std::string sim_file;               ///< "" = sim::DefaultSimConfigFile()
  std::string integrator;             ///< "" = as in the sim file; "arkode" | "cvode" | "rk4"
  double duration_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN = the type's default
  std::int64_t seed = -1;             ///< < 0 = as in the sim file
  std::string log_file;               ///< "" = no CSV
  double throttle_pct = 55.0;
  double upshift_rpm = 6500.0;
  double step_time_s = 1.0;
  double ramp_rate_radps = 0.005;
  double sine_amplitude_rad = 0.01;
  double sine_start_hz = 0.1;
  double sine_end_hz = 3.0;
};

/// Runs the manoeuvre and writes the JSON result to `out`. Returns 0 when the run succeeded, 2 when
/// it failed during the run (the JSON says why). Throws std::runtime_error for bad options or files.
int RunManeuverCommand(const ManeuverCommandOptions& options, std::ostream& out);

}  // namespace chicane::apps
