#pragma once
// PathReference: what the MPC tracks, sampled along the path's own arc length s (metres from the
// first point of the local path, never raw track coordinates: that keeps the NLP well scaled at
// full size). Fixed capacity, no allocation. Filled from planning::LocalPath by FillFromLocalPath.

#include <algorithm>
#include <array>
#include <string>

#include "models/scalar.h"
#include "planning/local_path.h"

namespace chicane::control::mpc {

struct PathReference {
  static constexpr int kCapacity = planning::LocalPath::kCapacity;
  /// Arc length from the first point, strictly increasing [m].
  std::array<double, kCapacity> s_m{};
  std::array<double, kCapacity> kappa_radpm{};    ///< curvature, positive to the left [1/m]
  std::array<double, kCapacity> v_ref_mps{};      ///< speed reference [m/s]
  std::array<double, kCapacity> width_left_m{};   ///< drivable width left of the path (n > 0) [m]
  std::array<double, kCapacity> width_right_m{};  ///< drivable width right of the path [m]
  std::array<double, kCapacity> bank_rad{};       ///< road bank, positive when the right side is higher
  int size = 0;

  /// At least two points, s strictly increasing, all values finite, widths >= 0.
  bool IsValid(std::string* error) const;

  /// Index i of the segment [s_i, s_{i+1}] holding s (clamped to the first/last segment).
  int Segment(double s) const noexcept {
    const auto begin = s_m.begin();
    const auto end = s_m.begin() + size;
    const auto it = std::upper_bound(begin, end, s);
    int i = static_cast<int>(it - begin) - 1;
    return std::clamp(i, 0, size - 2);
  }

  /// Piecewise-linear interpolation of table y at s, held constant outside [s_0, s_last] (zero
  /// slope there). Templated so the MPC differentiates through it.
  template <typename T>
  T Interpolate(const std::array<double, kCapacity>& y, const T& s) const {
    const double sv = models::ValueOf(s);
    if (sv <= s_m[0]) return T(y[0]);
    const int last = size - 1;
    if (sv >= s_m[static_cast<std::size_t>(last)]) return T(y[static_cast<std::size_t>(last)]);
    const auto i = static_cast<std::size_t>(Segment(sv));
    const double slope = (y[i + 1] - y[i]) / (s_m[i + 1] - s_m[i]);
    return T(y[i] + slope * (s - s_m[i]));
  }
  /// Slope dy/ds of the interpolation at s (0 outside the table).
  double Slope(const std::array<double, kCapacity>& y, double s) const noexcept {
    if (s <= s_m[0] || s >= s_m[static_cast<std::size_t>(size - 1)]) return 0.0;
    const auto i = static_cast<std::size_t>(Segment(s));
    return (y[i + 1] - y[i]) / (s_m[i + 1] - s_m[i]);
  }
};

/// Fills *ref from the planner's local path. LocalPath carries no track bounds yet, so the
/// drivable widths left/right of the path are given here (constant along the path). The s of the
/// reference is the path's own arc length from its first point: LocalPath::s_m wraps on closed
/// tracks, so each step uses the raceline s difference when it is positive and plausible, else the
/// geometric distance between the points. Returns false (leaving *ref with size 0) when the path
/// has fewer than two points or non-finite values.
bool FillFromLocalPath(const planning::LocalPath& path, double width_left_m, double width_right_m,
                       PathReference* ref) noexcept;

/// Arc length on the reference of the vehicle itself: the projection of the body origin (0, 0)
/// in B onto the local path's polyline, measured from its first point [m]. LocalPath points are
/// in the vehicle frame, so this needs no world coordinates.
double VehicleArcLength(const planning::LocalPath& path, const PathReference& ref) noexcept;

}  // namespace chicane::control::mpc
