#pragma once
// Pure pursuit (Coulter 1992) as in the paper's "Vehicle Control" pseudocode: the lookahead point is
// where the local path leaves the circle of radius L_d = min(L_min + k v, L_max) around the car's
// reference point (the origin of the path's frame B, the centre of gravity), and
//   alpha = atan2(y_la, x_la),   delta = K * atan(2 L sin(alpha) / l_d),
// where l_d is the distance to the lookahead point actually used (L_d when the path reaches the
// circle, otherwise the distance to the path's last point). For a car on a circle of radius R,
// tangent to it, the point on the circle at chord length l_d has sin(alpha) = l_d / (2 R), so the
// command is exactly atan(L / R): the kinematic steering angle of that circle.
// The command is clamped to +-max_steer_rad (the paper's 230 deg at the steering wheel = 0.2676 rad
// at the road wheels with ratio 15) and, optionally, to the angle whose kinematic lateral
// acceleration v^2 tan(delta) / L equals a friction limit.

#include <string>

#include "planning/local_path.h"

namespace chicane::control {

struct PurePursuitOptions {
  /// Wheelbase L used in the steering law [m]. Paper: 2.9718. Domain [0.5, 10].
  double wheelbase_m = 2.9718;
  /// Gain K on the steering angle (the paper's "steering gain Kp"). Domain (0, 5].
  double steering_gain = 1.0;
  /// k in L_d = min(L_min + k v, L_max) (the paper's "lookahead distance ratio" 0.63) [s].
  /// Domain [0, 10].
  double lookahead_time_s = 0.63;
  /// L_min [m]. Paper: 15. Domain (0, 500].
  double lookahead_min_m = 15.0;
  /// L_max [m]. Paper: 27. Domain [lookahead_min_m, 1000].
  double lookahead_max_m = 27.0;
  /// Road-wheel limit [rad]: 230 deg / 15 = 15.33 deg = 0.26762 rad. Domain (0, 1.2].
  double max_steer_rad = 0.26762;
  /// Optional speed-dependent limit |delta| <= atan(L a / v^2) with a this lateral acceleration
  /// (the friction limit, e.g. 0.95 mu g) [m/s^2]. 0 disables it (the paper has none). Domain [0, 100].
  double friction_limit_lateral_accel_mps2 = 0.0;
  /// Below this speed the friction limit is not applied [m/s]. Domain [0.1, 100].
  double friction_limit_min_speed_mps = 5.0;

  bool IsValid(std::string* error) const;
};

struct PurePursuitResult {
  double steer_rad = 0.0;           ///< clamped road-wheel command
  double steer_unclamped_rad = 0.0; ///< before either limit
  double steer_limit_rad = 0.0;     ///< the limit that applied this cycle (>0)
  double lookahead_m = 0.0;         ///< L_d from the speed
  double lookahead_used_m = 0.0;    ///< l_d: distance to the lookahead point actually used
  double lookahead_angle_rad = 0.0; ///< alpha
  double lookahead_x_m = 0.0, lookahead_y_m = 0.0;  ///< the point, in B
  bool path_too_short = false;      ///< the path ended inside the lookahead circle
  bool valid = false;               ///< false: empty path or non-finite input
};

class PurePursuit {
 public:
  /// Throws std::runtime_error if the options are invalid.
  explicit PurePursuit(const PurePursuitOptions& options);

  /// The steering command for a car at speed_mps (forward speed; negative is treated as 0).
  PurePursuitResult Compute(const planning::LocalPath& path, double speed_mps) const noexcept;

  /// L_d = min(L_min + k max(v, 0), L_max).
  double LookaheadDistance(double speed_mps) const noexcept;
  /// The steering limit at speed_mps: max_steer_rad, or the friction limit if smaller.
  double SteerLimit(double speed_mps) const noexcept;

  const PurePursuitOptions& options() const { return options_; }

 private:
  PurePursuitOptions options_;
};

}  // namespace chicane::control
