#pragma once
// Speed profile along a raceline by forward-backward integration under the limits of the shared
// vehicle model (models/): tyre friction with downforce and load transfer (ComputeNormalLoads, the
// Pacejka peak D(Fz) Fz per axle and the model's friction ellipse), engine power through the best
// gear (MaxDriveForce), drag and rolling resistance (the model's own outputs), and the brakes
// (pressure limit times the torque gains, each axle limited by its friction).
//
// Quasi-steady point mass on the path: at speed v on curvature kappa and bank b the tyres must give
// the lateral force m (v^2 kappa - g sin b) (gravity on the bank pushes to +y, i.e. helps left
// turns when the right side is higher), shared between the axles as in steady cornering
// (front lr/L, rear lf/L). What the friction ellipse leaves of each axle's longitudinal force,
// mu_x Fz sqrt(1 - (Fy / Fy_max)^2), bounds acceleration (rear axle, driven) and braking (both).
// Every capacity (tyre friction, drive force, brake force) is scaled by limit_fraction.

#include <limits>
#include <string>
#include <vector>

#include "models/vehicle_params.h"

namespace chicane::planning {

struct SpeedProfileOptions {
  /// Fraction of the model's tyre friction, drive force and brake force the profile may use.
  /// Domain (0, 1].
  double limit_fraction = 0.9;
  /// Optional speed cap [m/s]; infinity = none. Domain (0, inf].
  double v_max_mps = std::numeric_limits<double>::infinity();
  /// Throttle the profile may assume [%]. Domain (0, 100].
  double throttle_limit_pct = 100.0;
  /// Brake pressure the profile may assume on each axle [kPa]; NaN = the vehicle's maximum.
  /// Domain (0, brake_max_pressure_kPa].
  double brake_pressure_limit_kPa = std::numeric_limits<double>::quiet_NaN();
  /// Lowest speed anywhere (keeps the lap time finite on absurd curvature) [m/s]. Domain (0, 50].
  double v_min_mps = 1.0;
  /// Upper end of the search for the cornering speed [m/s]. Domain (0, 500].
  double v_search_max_mps = 150.0;

  bool IsValid(std::string* error) const;
};

/// The model's limits at a point; every function is a pure evaluation of models/ functions.
class SpeedLimits {
 public:
  SpeedLimits(const models::VehicleParams& params, const SpeedProfileOptions& options);

  /// Highest speed at which both axles can give the lateral force on curvature kappa and bank.
  double MaxCorneringSpeed(double kappa_radpm, double bank_rad) const;
  /// Largest forward acceleration at speed v (may be negative above the top speed) [m/s^2].
  double MaxAcceleration(double v_mps, double kappa_radpm, double bank_rad) const;
  /// Largest deceleration at speed v, positive [m/s^2].
  double MaxDeceleration(double v_mps, double kappa_radpm, double bank_rad) const;
  /// Drag plus rolling resistance at speed v straight ahead, from the model's outputs [N].
  double Resistance(double v_mps, double bank_rad) const;

  const models::VehicleParams& params() const { return params_; }
  const SpeedProfileOptions& options() const { return options_; }

 private:
  /// Longitudinal force left on each axle at speed v, longitudinal acceleration ax.
  void LongitudinalCapacity(double v, double ax, double kappa, double bank, double* front_N, double* rear_N,
                            bool* lateral_ok) const;

  models::VehicleParams params_;
  SpeedProfileOptions options_;
  double brake_force_front_N_ = 0.0;  ///< at the pressure limit, before friction
  double brake_force_rear_N_ = 0.0;
};

struct SpeedProfileResult {
  enum class Status { kOk, kFailed };
  Status status = Status::kFailed;
  std::string message;
  std::vector<double> v_mps;         ///< at each point
  std::vector<double> v_corner_mps;  ///< the cornering limit alone at each point
  std::vector<double> ax_mps2;       ///< on the segment from point i to i + 1: (v_{i+1}^2 - v_i^2) / (2 ds)
  double lap_time_s = 0.0;           ///< sum of ds over the mean speed of each segment
  double v_top_mps = 0.0;
  double v_min_mps = 0.0;
};

/// s_m: arc length at each point (s_m[0] = 0); closed: the last point connects to the first over
/// `closing_ds_m`. kappa and bank at each point.
SpeedProfileResult ComputeSpeedProfile(const SpeedLimits& limits, const std::vector<double>& s_m,
                                       const std::vector<double>& kappa_radpm, const std::vector<double>& bank_rad,
                                       bool closed, double closing_ds_m);

}  // namespace chicane::planning
