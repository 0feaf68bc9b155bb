#pragma once
// Synthetic constant-curvature paths and a world-frame plant for the MPC tests. The plant
// integrates models::ComputeStateDerivative in world coordinates (x, y, psi), independently of
// the MPC's path-coordinate formulation; the conversions below are exact for a straight line and
// for a circle.

#include <cmath>

#include "control/mpc/path_model.h"
#include "control/mpc/path_reference.h"
#include "models/single_track.h"

namespace chicane::control::mpc::testing {

/// A path through the origin heading +x: straight (radius 0 = infinite) or a left circle of the
/// given radius, centred at (0, R).
struct SyntheticPath {
  double radius_m = 0.0;  ///< 0: straight line
  double v_ref_mps = 50.0;
  double width_m = 6.0;   ///< drivable width each side

  /// Path coordinates (s, n, mu) of a world pose.
  void ToPath(double x, double y, double psi, double* s, double* n, double* mu) const {
    if (radius_m <= 0.0) {
      *s = x;
      *n = y;
      *mu = psi;
      return;
    }
    const double R = radius_m;
    const double dx = x;
    const double dy = y - R;
    const double phi = std::atan2(dx, -dy);  // path point C + R (sin phi, -cos phi)
    *s = R * phi;
    *n = R - std::hypot(dx, dy);
    *mu = std::remainder(psi - phi, 2.0 * M_PI);
  }
  /// World pose of path coordinates (s, n, mu).
  void ToWorld(double s, double n, double mu, double* x, double* y, double* psi) const {
    if (radius_m <= 0.0) {
      *x = s;
      *y = n;
      *psi = mu;
      return;
    }
    const double R = radius_m;
    const double phi = s / R;
    *x = (R - n) * std::sin(phi);
    *y = R - (R - n) * std::cos(phi);
    *psi = phi + mu;
  }
  double kappa() const { return radius_m > 0.0 ? 1.0 / radius_m : 0.0; }

  /// Reference from arc length s_begin, `points` points every `step_m`; its s starts at 0.
  PathReference Reference(double s_begin, int points = 120, double step_m = 2.0) const {
    PathReference ref;
    ref.size = points;
    for (int i = 0; i < points; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ref.s_m[k] = step_m * i;
      ref.kappa_radpm[k] = kappa();
      ref.v_ref_mps[k] = v_ref_mps;
      ref.width_left_m[k] = width_m;
      ref.width_right_m[k] = width_m;
      ref.bank_rad[k] = 0.0;
    }
    (void)s_begin;
    return ref;
  }
};

/// Fine classical RK4 of the shared model in world coordinates with the input held.
inline void IntegrateWorld(const models::VehicleParams& p, const models::Input<double>& u, double duration_s,
                           double h_max_s, models::StateVector<double>* x) {
  const int steps = std::max(1, static_cast<int>(std::ceil(duration_s / h_max_s - 1e-9)));
  const double h = duration_s / steps;
  const models::Road<double> road{};
  models::StateVector<double> k1, k2, k3, k4;
  for (int i = 0; i < steps; ++i) {
    models::ComputeStateDerivative(p, *x, u, road, &k1);
    models::StateVector<double> a = *x + 0.5 * h * k1;
    models::ComputeStateDerivative(p, a, u, road, &k2);
    a = *x + 0.5 * h * k2;
    models::ComputeStateDerivative(p, a, u, road, &k3);
    a = *x + h * k3;
    models::ComputeStateDerivative(p, a, u, road, &k4);
    *x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

/// Path state of a world state on the synthetic path, s relative to s_origin.
inline PathState<double> ToPathState(const SyntheticPath& path, const models::StateVector<double>& x, double s_origin) {
  PathState<double> z{};
  for (int i = 0; i < kNumPathStates; ++i) z[static_cast<std::size_t>(i)] = x[i];
  path.ToPath(x[models::kX], x[models::kY], x[models::kPsi], &z[kS], &z[kN], &z[kMu]);
  z[kS] -= s_origin;
  return z;
}

}  // namespace chicane::control::mpc::testing
