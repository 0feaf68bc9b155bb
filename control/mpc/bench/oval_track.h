#pragma once
// A synthetic oval for the MPC benchmark: two straights and two constant-radius left turns, with
// exact arc-length parametrisation and projection.

#include <algorithm>
#include <cmath>

#include "control/mpc/path_reference.h"

namespace chicane::control::mpc::bench {

class OvalTrack {
 public:
  OvalTrack(double straight_m, double radius_m) : ls_(straight_m), r_(radius_m) {}
  double length_m() const { return 2.0 * ls_ + 2.0 * M_PI * r_; }

  /// Pose and curvature of the centre line at arc length s (wrapped).
  void At(double s, double* x, double* y, double* psi, double* kappa) const {
    s = Wrap(s);
    const double arc = M_PI * r_;
    if (s < ls_) {
      *x = s, *y = 0.0, *psi = 0.0, *kappa = 0.0;
    } else if (s < ls_ + arc) {
      const double phi = (s - ls_) / r_;
      *x = ls_ + r_ * std::sin(phi), *y = r_ - r_ * std::cos(phi), *psi = phi, *kappa = 1.0 / r_;
    } else if (s < 2.0 * ls_ + arc) {
      *x = ls_ - (s - ls_ - arc), *y = 2.0 * r_, *psi = M_PI, *kappa = 0.0;
    } else {
      const double phi = (s - 2.0 * ls_ - arc) / r_;
      *x = -r_ * std::sin(phi), *y = r_ + r_ * std::cos(phi), *psi = M_PI + phi, *kappa = 1.0 / r_;
    }
  }
  double Kappa(double s) const {
    double x, y, psi, k;
    At(s, &x, &y, &psi, &k);
    return k;
  }

  /// Nearest centre-line point: arc length s, signed offset n (left positive), heading error mu.
  void Project(double x, double y, double psi, double* s, double* n, double* mu) const {
    const double arc = M_PI * r_;
    double best = 1e300;
    *s = 0.0;
    *n = 0.0;
    auto consider = [&](double cand_s, double d, double cand_n) {
      if (d < best) best = d, *s = cand_s, *n = cand_n;
    };
    // Straight 1: y = 0, x in [0, ls], heading +x.
    {
      const double t = std::clamp(x, 0.0, ls_);
      consider(t, std::hypot(x - t, y), y);
    }
    // Straight 2: y = 2R, x from ls down to 0, heading -x.
    {
      const double t = std::clamp(ls_ - x, 0.0, ls_);
      consider(ls_ + arc + t, std::hypot(x - (ls_ - t), y - 2.0 * r_), 2.0 * r_ - y);
    }
    // Turn 1: centre (ls, R), covers x >= ls.
    if (x >= ls_) {
      const double dx = x - ls_, dy = y - r_;
      const double phi = std::atan2(dx, -dy);  // 0 at the start (bottom), pi at the top
      consider(ls_ + r_ * std::clamp(phi, 0.0, M_PI), std::abs(std::hypot(dx, dy) - r_), r_ - std::hypot(dx, dy));
    }
    // Turn 2: centre (0, R), covers x <= 0.
    if (x <= 0.0) {
      const double dx = x, dy = y - r_;
      const double phi = std::atan2(-dx, dy);  // 0 at the top, pi at the bottom
      consider(2.0 * ls_ + arc + r_ * std::clamp(phi, 0.0, M_PI), std::abs(std::hypot(dx, dy) - r_),
               r_ - std::hypot(dx, dy));
    }
    double px, py, ppsi, k;
    At(*s, &px, &py, &ppsi, &k);
    *mu = std::remainder(psi - ppsi, 2.0 * M_PI);
  }

  /// MPC reference from arc length s_begin: `points` points every step_m, s from 0.
  void Reference(double s_begin, double v_ref_mps, double width_m, int points, double step_m, PathReference* ref) const {
    ref->size = points;
    for (int i = 0; i < points; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ref->s_m[k] = step_m * i;
      ref->kappa_radpm[k] = Kappa(s_begin + step_m * i);
      ref->v_ref_mps[k] = v_ref_mps;
      ref->width_left_m[k] = width_m;
      ref->width_right_m[k] = width_m;
      ref->bank_rad[k] = 0.0;
    }
  }

  double Wrap(double s) const {
    const double L = length_m();
    s = std::fmod(s, L);
    return s < 0.0 ? s + L : s;
  }

 private:
  double ls_, r_;
};

}  // namespace chicane::control::mpc::bench
