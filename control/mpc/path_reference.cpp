#include "control/mpc/path_reference.h"

#include <cmath>
#include <string>

namespace chicane::control::mpc {

bool PathReference::IsValid(std::string* error) const {
  auto fail = [error](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (size < 2 || size > kCapacity) return fail("size: need 2.." + std::to_string(kCapacity) + " points");
  for (int i = 0; i < size; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(s_m[k]) || !std::isfinite(kappa_radpm[k]) || !std::isfinite(v_ref_mps[k]) ||
        !std::isfinite(width_left_m[k]) || !std::isfinite(width_right_m[k]) || !std::isfinite(bank_rad[k])) {
      return fail("point " + std::to_string(i) + ": non-finite value");
    }
    if (width_left_m[k] < 0.0 || width_right_m[k] < 0.0) return fail("point " + std::to_string(i) + ": negative width");
    if (i > 0 && !(s_m[k] > s_m[k - 1])) return fail("s_m: not strictly increasing at point " + std::to_string(i));
  }
  return true;
}

bool FillFromLocalPath(const planning::LocalPath& path, double width_left_m, double width_right_m,
                       PathReference* ref) noexcept {
  ref->size = 0;
  const int n = std::min(path.size, PathReference::kCapacity);
  if (n < 2) return false;
  double s = 0.0;
  int out = 0;
  for (int i = 0; i < n; ++i) {
    const planning::PathPoint& p = path.points[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.s_m) || !std::isfinite(p.kappa_radpm) || !std::isfinite(p.v_ref_mps) ||
        !std::isfinite(p.bank_rad) || !std::isfinite(p.x_m) || !std::isfinite(p.y_m)) {
      return false;
    }
    if (i > 0) {
      const planning::PathPoint& q = path.points[static_cast<std::size_t>(i - 1)];
      const double geometric = std::hypot(p.x_m - q.x_m, p.y_m - q.y_m);
      const double ds = p.s_m - q.s_m;
      // The raceline s is exact; across the wrap of a closed track it jumps back: use geometry.
      const double step = (ds > 0.0 && ds < 2.0 * geometric + 1.0) ? ds : geometric;
      if (!(step > 1e-6)) continue;  // duplicate point
      s += step;
    }
    const auto k = static_cast<std::size_t>(out);
    ref->s_m[k] = s;
    ref->kappa_radpm[k] = p.kappa_radpm;
    ref->v_ref_mps[k] = p.v_ref_mps;
    ref->width_left_m[k] = width_left_m;
    ref->width_right_m[k] = width_right_m;
    ref->bank_rad[k] = p.bank_rad;
    ++out;
  }
  if (out < 2) return false;
  ref->size = out;
  return true;
}

double VehicleArcLength(const planning::LocalPath& path, const PathReference& ref) noexcept {
  // Nearest point of the polyline to the origin of B, searched over all segments (the path is
  // short); the reference s of the segment start plus the projection along it.
  const int n = std::min(path.size, PathReference::kCapacity);
  if (n < 2 || ref.size < 2) return 0.0;
  double best_d2 = 1e300;
  double best_s = 0.0;
  int r = 0;  // reference index of segment start (FillFromLocalPath may have dropped duplicates)
  for (int i = 0; i + 1 < n && r + 1 < ref.size; ++i) {
    const planning::PathPoint& a = path.points[static_cast<std::size_t>(i)];
    const planning::PathPoint& b = path.points[static_cast<std::size_t>(i + 1)];
    const double dx = b.x_m - a.x_m;
    const double dy = b.y_m - a.y_m;
    const double len2 = dx * dx + dy * dy;
    if (len2 < 1e-12) continue;
    double t = -(a.x_m * dx + a.y_m * dy) / len2;
    t = std::clamp(t, 0.0, 1.0);
    const double px = a.x_m + t * dx;
    const double py = a.y_m + t * dy;
    const double d2 = px * px + py * py;
    const auto rk = static_cast<std::size_t>(r);
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = ref.s_m[rk] + t * (ref.s_m[rk + 1] - ref.s_m[rk]);
    }
    ++r;
  }
  return best_s;
}

}  // namespace chicane::control::mpc
