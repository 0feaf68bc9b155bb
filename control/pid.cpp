#include "control/pid.h"

#include <algorithm>
#include <cmath>

namespace chicane::control {

bool PidOptions::IsValid(std::string* error) const {
  auto ok = [](double v, double hi) { return std::isfinite(v) && v >= 0.0 && v <= hi; };
  const char* bad = nullptr;
  if (!ok(kp, 1e6)) bad = "kp: outside [0, 1e6]";
  else if (!ok(ki, 1e6)) bad = "ki: outside [0, 1e6]";
  else if (!ok(kd, 1e6)) bad = "kd: outside [0, 1e6]";
  else if (!ok(integral_max, 1e9)) bad = "integral_max: outside [0, 1e9]";
  else if (!ok(integral_term_max, 1e9)) bad = "integral_term_max: outside [0, 1e9]";
  if (bad != nullptr && error != nullptr) *error = bad;
  return bad == nullptr;
}

double Pid::Update(double e, double dt_s, bool fresh) noexcept {
  if (!std::isfinite(e) || !(dt_s > 0.0) || !std::isfinite(dt_s)) return 0.0;
  if (fresh) has_previous_ = false;
  integral_ = std::clamp(integral_ + e * dt_s, -options_.integral_max, options_.integral_max);
  p_ = options_.kp * e;
  i_ = std::clamp(options_.ki * integral_, -options_.integral_term_max, options_.integral_term_max);
  d_ = has_previous_ ? options_.kd * (e - previous_error_) / dt_s : 0.0;
  previous_error_ = e;
  has_previous_ = true;
  return p_ + i_ + d_;
}

}  // namespace chicane::control
