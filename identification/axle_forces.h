#pragma once
// Axle lateral forces, slip angles and normal loads from a conditioned log.
//
// Newton-Euler of the single-track model (models/single_track.h) solved for the two axle forces,
// with a_y the accelerometer's specific force at the CoG (sum of non-gravitational forces / m):
//   m a_y     = F_yf,B + F_yr                 (lateral balance)
//   Iz r'     = lf F_yf,B - lr F_yr          (yaw balance)
//   =>  F_yf,B = (m lr a_y + Iz r') / L,   F_yr = (m lf a_y - Iz r') / L,
// and the front tyre force in the wheel frame F_yf = F_yf,B / cos(delta) (the front longitudinal
// force's share F_xf sin(delta) is neglected: samples with front brake pressure are not used).
// A kinematic lateral acceleration (vy' + vx r, e.g. from GNSS velocity) contains gravity on a
// bank and is converted first: a_y = a_kin - g sin(bank).
// Slip angles come from models::ComputeSlipAngles, normal loads (weight on the bank, downforce,
// longitudinal load transfer) from models::ComputeNormalLoads: the shared model, not a copy.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "identification/conditioning.h"
#include "identification/log_reader.h"
#include "models/vehicle_params.h"

namespace chicane::identification {

struct AxleSampleOptions {
  /// Samples slower than this are not used (slip angles are ill-conditioned at low speed) [m/s].
  /// Domain [1, 100].
  double min_speed_mps = 10.0;
  /// Samples with either brake pressure above this are not used (combined slip) [kPa]. Domain [0, 1e4].
  double max_brake_kPa = 50.0;
  bool IsValid(std::string* error) const;
};

/// One entry per conditioned sample, concatenated over segments.
struct AxleSamples {
  std::vector<double> t_s, vx_mps, ax_mps2, ay_mps2;
  std::vector<double> alpha_front_rad, alpha_rear_rad;
  std::vector<double> force_front_N, force_rear_N;  ///< lateral, each axle's wheel frame
  std::vector<double> load_front_N, load_rear_N;
  /// Variance of the slip-angle noise (from the filtered noise estimate, linearised) [rad^2].
  std::vector<double> var_alpha_front, var_alpha_rear;
  std::vector<std::uint8_t> usable;   ///< passes speed and brake limits
  std::vector<std::uint32_t> segment; ///< conditioned segment index
  std::size_t dropped_low_speed = 0, dropped_braking = 0;
  std::size_t size() const { return t_s.size(); }
};

/// `steer_rad[s]` is the road-wheel angle at the tyres for segment s (delay and lag compensated).
AxleSamples ComputeAxleSamples(const models::VehicleParams& p, const ConditionedLog& log,
                               const std::vector<std::vector<double>>& steer_rad, LateralAccelerationKind ay_kind,
                               const AxleSampleOptions& options);

}  // namespace chicane::identification
