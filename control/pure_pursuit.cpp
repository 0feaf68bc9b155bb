#include "control/pure_pursuit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chicane::control {

namespace {
bool In(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
}  // namespace

bool PurePursuitOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!In(wheelbase_m, 0.5, 10.0)) return fail("wheelbase_m: outside [0.5, 10]");
  if (!In(steering_gain, 1e-9, 5.0)) return fail("steering_gain: outside (0, 5]");
  if (!In(lookahead_time_s, 0.0, 10.0)) return fail("lookahead_time_s: outside [0, 10]");
  if (!In(lookahead_min_m, 1e-6, 500.0)) return fail("lookahead_min_m: outside (0, 500]");
  if (!In(lookahead_max_m, lookahead_min_m, 1000.0)) return fail("lookahead_max_m: outside [lookahead_min_m, 1000]");
  if (!In(max_steer_rad, 1e-6, 1.2)) return fail("max_steer_rad: outside (0, 1.2]");
  if (!In(friction_limit_lateral_accel_mps2, 0.0, 100.0))
    return fail("friction_limit_lateral_accel_mps2: outside [0, 100]");
  if (!In(friction_limit_min_speed_mps, 0.1, 100.0)) return fail("friction_limit_min_speed_mps: outside [0.1, 100]");
  return true;
}

PurePursuit::PurePursuit(const PurePursuitOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::runtime_error("PurePursuitOptions: " + why);
}

double PurePursuit::LookaheadDistance(double speed_mps) const noexcept {
  const double v = std::max(speed_mps, 0.0);
  return std::min(options_.lookahead_min_m + options_.lookahead_time_s * v, options_.lookahead_max_m);
}

double PurePursuit::SteerLimit(double speed_mps) const noexcept {
  double limit = options_.max_steer_rad;
  const double a = options_.friction_limit_lateral_accel_mps2;
  if (a > 0.0 && speed_mps > options_.friction_limit_min_speed_mps) {
    limit = std::min(limit, std::atan(options_.wheelbase_m * a / (speed_mps * speed_mps)));
  }
  return limit;
}

PurePursuitResult PurePursuit::Compute(const planning::LocalPath& path, double speed_mps) const noexcept {
  PurePursuitResult r;
  const int n = std::min(path.size, planning::LocalPath::kCapacity);
  if (n < 1 || !std::isfinite(speed_mps)) return r;
  const double ld = LookaheadDistance(speed_mps);
  r.lookahead_m = ld;

  // First crossing of the circle |p| = ld going outward along the path.
  double px = path.points[static_cast<std::size_t>(n - 1)].x_m;
  double py = path.points[static_cast<std::size_t>(n - 1)].y_m;
  r.path_too_short = true;
  for (int i = 0; i < n; ++i) {
    const planning::PathPoint& b = path.points[static_cast<std::size_t>(i)];
    if (std::hypot(b.x_m, b.y_m) < ld) continue;
    if (i == 0) {  // the path starts outside the circle: aim at its first point
      px = b.x_m;
      py = b.y_m;
    } else {
      const planning::PathPoint& a = path.points[static_cast<std::size_t>(i - 1)];
      // |a + t (b - a)| = ld with |a| < ld <= |b|: one root in (0, 1].
      const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
      const double qa = dx * dx + dy * dy;
      const double qb = 2.0 * (a.x_m * dx + a.y_m * dy);
      const double qc = a.x_m * a.x_m + a.y_m * a.y_m - ld * ld;
      const double disc = std::max(qb * qb - 4.0 * qa * qc, 0.0);
      const double t = qa > 0.0 ? std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0) : 1.0;
      px = a.x_m + t * dx;
      py = a.y_m + t * dy;
    }
    r.path_too_short = false;
    break;
  }
  const double used = std::hypot(px, py);
  if (!std::isfinite(used) || used < 1e-6) return r;
  r.lookahead_x_m = px;
  r.lookahead_y_m = py;
  r.lookahead_used_m = used;
  r.lookahead_angle_rad = std::atan2(py, px);
  r.steer_unclamped_rad =
      options_.steering_gain * std::atan(2.0 * options_.wheelbase_m * std::sin(r.lookahead_angle_rad) / used);
  r.steer_limit_rad = SteerLimit(speed_mps);
  r.steer_rad = std::clamp(r.steer_unclamped_rad, -r.steer_limit_rad, r.steer_limit_rad);
  r.valid = true;
  return r;
}

}  // namespace chicane::control
