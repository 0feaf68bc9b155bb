#pragma once
// A discrete PID on an error e (the speed error dv = v_ref - v in the longitudinal controller):
//   I_k   = clamp(I_{k-1} + e_k dt, -integral_max, integral_max)      (the integral state, e * s)
//   u_k   = kp e_k + clamp(ki I_k, -integral_term_max, integral_term_max) + kd (e_k - e_{k-1}) / dt
// The paper's table gives one "integral max" per PID without saying what it bounds; both readings
// are expressible: integral_max bounds the state and integral_term_max bounds ki * I (the default
// reading of the paper's table, as ROS control_toolbox's i_clamp; see docs/notes/issue-4.md).
// The derivative is zero on the first update after Reset() or after a pause (Update with
// fresh = true), so a branch that was inactive does not kick with a stale error.
// No output clamp here: the caller clamps (the brake uses clamp(-u, 0, max)).

#include <string>

namespace chicane::control {

struct PidOptions {
  double kp = 0.0;                 ///< output per unit error. Domain [0, 1e6].
  double ki = 0.0;                 ///< output per unit error-second. Domain [0, 1e6].
  double kd = 0.0;                 ///< output per unit error-rate. Domain [0, 1e6].
  double integral_max = 1e9;       ///< bound on the integral state |I| (error * s). Domain [0, 1e9].
  double integral_term_max = 1e9;  ///< bound on |ki I| (output units). Domain [0, 1e9].

  bool IsValid(std::string* error) const;
};

class Pid {
 public:
  explicit Pid(const PidOptions& options) : options_(options) {}

  /// One update with error e over dt_s > 0 since the previous one. fresh = true drops the
  /// derivative memory (first call after a pause). Returns the unclamped output.
  double Update(double e, double dt_s, bool fresh) noexcept;
  void Reset() noexcept {
    integral_ = 0.0;
    has_previous_ = false;
  }
  double integral() const { return integral_; }
  double p_term() const { return p_; }
  double i_term() const { return i_; }
  double d_term() const { return d_; }
  const PidOptions& options() const { return options_; }

 private:
  PidOptions options_;
  double integral_ = 0.0;
  double previous_error_ = 0.0;
  bool has_previous_ = false;
  double p_ = 0.0, i_ = 0.0, d_ = 0.0;
};

}  // namespace chicane::control
