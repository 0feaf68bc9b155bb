#pragma once
// Local paths with known geometry for the controller and supervisor tests.

#include <cmath>

#include "planning/local_path.h"

namespace chicane::control::testing {

/// A car at the origin of B heading +x on a circle of radius R (positive: centre on the left at
/// (0, R)); points every step_m of arc from s = 0, all with speed v_ref.
inline planning::LocalPath CirclePath(double radius_m, double step_m, int n, double v_ref_mps) {
  planning::LocalPath p;
  p.size = n;
  p.status = planning::PathStatus::kOk;
  for (int i = 0; i < n; ++i) {
    const double s = step_m * i;
    const double phi = s / radius_m;
    planning::PathPoint& q = p.points[static_cast<std::size_t>(i)];
    q.x_m = radius_m * std::sin(phi);
    q.y_m = radius_m * (1.0 - std::cos(phi));
    q.psi_rad = phi;
    q.s_m = s;
    q.kappa_radpm = 1.0 / radius_m;
    q.v_ref_mps = v_ref_mps;
    q.x_world_m = q.x_m;
    q.y_world_m = q.y_m;
    q.psi_world_rad = phi;
  }
  return p;
}

/// A straight line parallel to x at lateral offset y_m, points every step_m from x = 0.
inline planning::LocalPath StraightPath(double y_m, double step_m, int n, double v_ref_mps) {
  planning::LocalPath p;
  p.size = n;
  p.status = planning::PathStatus::kOk;
  for (int i = 0; i < n; ++i) {
    planning::PathPoint& q = p.points[static_cast<std::size_t>(i)];
    q.x_m = step_m * i;
    q.y_m = y_m;
    q.s_m = q.x_m;
    q.v_ref_mps = v_ref_mps;
    q.x_world_m = q.x_m;
    q.y_world_m = q.y_m;
  }
  return p;
}

}  // namespace chicane::control::testing
