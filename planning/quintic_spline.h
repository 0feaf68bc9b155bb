#pragma once
// A closed raceline as a periodic quintic spline through its points, parameterised by the chord
// length u (close to the arc length). Each segment is the quintic Hermite polynomial of the
// position, first and second derivative at its two knots, so position, heading and curvature are
// continuous by construction; the knot derivatives solve the periodic system that also makes the
// third and fourth derivatives continuous (a C4 interpolating quintic spline).
// Speed, bank and the profile's acceleration are interpolated linearly between knots.
// Built once (setup); every query is noexcept and allocation-free.

#include <Eigen/Core>

#include <vector>

#include "planning/raceline.h"

namespace chicane::planning {

struct SplineSample {
  double x_m = 0.0, y_m = 0.0;
  double dx = 0.0, dy = 0.0;    ///< d/du
  double ddx = 0.0, ddy = 0.0;  ///< d2/du2
  double kappa_radpm = 0.0;
  double psi_rad = 0.0;
  double v_ref_mps = 0.0;
  double bank_rad = 0.0;
};

class ClosedQuinticSpline {
 public:
  /// Throws std::runtime_error if the raceline is open or has fewer than 5 points.
  explicit ClosedQuinticSpline(const Raceline& raceline);

  double length() const { return length_; }
  int num_segments() const { return static_cast<int>(u_.size()); }
  double knot(int i) const { return u_[static_cast<std::size_t>(i)]; }
  double max_v_ref_mps() const { return max_v_; }

  /// Wraps u into [0, length).
  double Wrap(double u) const noexcept;
  /// Segment containing the wrapped u, searching from `hint` (pass -1 for a binary search).
  int FindSegment(double u_wrapped, int hint) const noexcept;
  /// Evaluates at u (any real; wrapped). `segment` is a hint in and the segment used out.
  SplineSample Evaluate(double u, int* segment) const noexcept;
  /// Position and derivatives only, up to the k-th (k <= 4) for the continuity test.
  Eigen::Vector2d Derivative(double u, int order, int* segment) const noexcept;

 private:
  std::vector<double> u_;                    ///< knot parameters, u_[0] = 0
  std::vector<double> h_;                    ///< segment lengths in u
  std::vector<Eigen::Matrix<double, 2, 6>> c_;  ///< polynomial coefficients in t = (u - u_i) / h_i
  std::vector<double> v_, bank_;
  double length_ = 0.0;
  double max_v_ = 0.0;
};

}  // namespace chicane::planning
