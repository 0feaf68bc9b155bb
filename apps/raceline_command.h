#pragma once
// `chicane raceline`: track file -> minimum-curvature raceline with speed profile (CSV).

#include <cmath>
#include <limits>
#include <string>

namespace chicane::apps {

struct RacelineCommandOptions {
  std::string track_file;        ///< centre line CSV or KML; empty with no bounds: the embedded IMS
  std::string left_bound_file;   ///< with right_bound_file instead of track_file (TMS-style bounds)
  std::string right_bound_file;
  std::string out_file;          ///< CSV to write (required)
  std::string vehicle_file;      ///< empty: config/av24.yaml
  double step_m = 3.0;
  double smoothing_sigma_m = 6.0;
  double safety_margin_m = 1.0;   ///< beyond half the car width (planning::MinCurvatureOptions)
  double limit_fraction = 0.9;
  double v_max_mps = std::numeric_limits<double>::infinity();
  double brake_pressure_limit_kPa = std::numeric_limits<double>::quiet_NaN();
  /// Bank of the turns for tracks without banking [rad]; NaN = none, except the embedded IMS
  /// default, whose turns get kImsTurnBankRad.
  double turn_bank_rad = std::numeric_limits<double>::quiet_NaN();
  bool kml_has_origin = false;
  double origin_latitude_deg = 0.0, origin_longitude_deg = 0.0, origin_altitude_m = 0.0;
};

/// Runs the command, printing the report to stdout. Throws std::runtime_error on failure.
void RunRacelineCommand(const RacelineCommandOptions& options);

}  // namespace chicane::apps
