#pragma once
// The paper's longitudinal controller (its "Vehicle Control" pseudocode), with
// dv = v_ref - v_car, v_ref the speed of the local path's second point (index 1):
//   dv >  throttle_deadband:  throttle = clamp(PID_throttle(dv), 0, throttle_max), brake = 0
//   dv < -brake_deadband:     brake = clamp(-PID_brake(dv), 0, brake_max),        throttle = 0
//   otherwise:                throttle = 0, brake = 0 (engine braking)
// Deadbands are in m/s (the pseudocode compares them with dv; the table's "%" for the brake
// deadband is a misprint). Each PID runs only while its branch is active (as in the pseudocode);
// its integral state is kept across pauses, its derivative memory is not (see pid.h).

#include <string>

#include "control/pid.h"

namespace chicane::control {

struct LongitudinalOptions {
  /// Which local-path point gives v_ref (the paper: the second, index 1). Domain [0, 255].
  int reference_point_index = 1;
  double throttle_deadband_mps = 0.2;  ///< Domain [0, 10].
  double brake_deadband_mps = 0.4;     ///< Domain [0, 10].
  double throttle_max_pct = 55.0;      ///< Domain (0, 100].
  double brake_max_kPa = 1800.0;       ///< Domain (0, 20000].
  /// Throttle PID on dv: kp [%/(m/s)], ki [%/m], kd [% s/m], integral_max [m], term max [%].
  /// The paper's "integral max 0.5" is read as the bound on the term ki I (see pid.h and
  /// config/controllers/pp.yaml for why); the state is unbounded.
  PidOptions throttle_pid{17.0, 16.0, 1.1, 1e6, 0.5};
  /// Brake PID on dv (output negated): kp [kPa/(m/s)], ki [kPa/m], kd [kPa s/m], integral_max
  /// [m], term max [kPa] (the table's 15, irrelevant with ki = 0).
  PidOptions brake_pid{300.0, 0.0, 2.0, 1e6, 15.0};

  bool IsValid(std::string* error) const;
};

enum class LongitudinalMode : int { kThrottle = 1, kCoast = 0, kBrake = -1 };

struct LongitudinalResult {
  double throttle_pct = 0.0;
  double brake_kPa = 0.0;
  double v_ref_mps = 0.0;
  double speed_error_mps = 0.0;  ///< dv
  LongitudinalMode mode = LongitudinalMode::kCoast;
};

class LongitudinalController {
 public:
  /// Throws std::runtime_error on invalid options.
  explicit LongitudinalController(const LongitudinalOptions& options);
  /// One step with the reference and measured speeds over dt_s > 0.
  LongitudinalResult Step(double v_ref_mps, double v_mps, double dt_s) noexcept;
  void Reset() noexcept;
  const LongitudinalOptions& options() const { return options_; }
  const Pid& throttle_pid() const { return throttle_; }
  const Pid& brake_pid() const { return brake_; }

 private:
  LongitudinalOptions options_;
  Pid throttle_, brake_;
  LongitudinalMode previous_mode_ = LongitudinalMode::kCoast;
};

}  // namespace chicane::control
