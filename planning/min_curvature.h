#pragma once
// Offline minimum-curvature raceline (Heilmeier et al., "Minimum curvature trajectory planning and
// control for an autonomous race car", Vehicle System Dynamics 58(10), 2020, as used by TUM's
// global_racetrajectory_optimization).
//
// The raceline is the reference line shifted along its left normals: p_i = r_i + alpha_i n_i.
// Curvature at each point comes from central differences of the three neighbouring points,
//   kappa_i = (x' y'' - y' x'') / (x'^2 + y'^2)^(3/2),  x' = (x_{i+1} - x_{i-1}) / 2,  x'' = x_{i+1} - 2 x_i + x_{i-1},
// so kappa_i depends on alpha_{i-1..i+1} only. Each iteration linearises kappa around the current
// offsets and solves the QP  min sum_i (kappa_i^k + J_i (alpha - alpha^k))^2  subject to
//   -(w_right_i - half width - margin) <= alpha_i <= w_left_i - half width - margin
// and a trust region; the Hessian is banded (pentadiagonal, with corners on closed tracks), and the
// bounds are inequalities, so it is solved with Ipopt (MUMPS on the sparse Hessian). A step is
// accepted when it lowers the exact sum of squared curvatures, otherwise the trust region halves.
// The reference line is smoothed (Gaussian along the arc length) and resampled at equal steps first.

#include <string>
#include <vector>

#include "planning/geometry.h"
#include "planning/track.h"

namespace chicane::planning {

struct MinCurvatureOptions {
  /// Step of the resampled reference line, which is also the raceline's point spacing [m]. Domain [0.5, 50].
  double step_m = 3.0;
  /// Standard deviation of the Gaussian smoothing of the reference line before optimising [m];
  /// 0 disables it. Domain [0, 500].
  double smoothing_sigma_m = 6.0;
  /// Overall vehicle width; half of it is kept from each boundary [m]. Domain (0, 10].
  double vehicle_width_m = 1.9;
  /// Extra distance kept from each boundary beyond half the car width [m]. Domain [0, 20].
  /// 1.0 m: the baseline drifts up to ~0.85 m outward of the line in IMS's turns at 56 m/s, so
  /// 0.5 m left only 0.3-0.45 m from the car's edge to the wall (docs/notes/issue-3.md).
  double safety_margin_m = 1.0;
  /// Outer iterations (QPs). Domain [1, 1000].
  int max_iterations = 30;
  /// Converged when the largest change of any offset in an iteration is below this [m]. Domain (0, 1].
  double tolerance_m = 1e-3;
  /// Initial trust region on the offset change per iteration [m]. Domain (0, 100].
  double trust_region_m = 4.0;
  /// Ipopt print_level (0 silent .. 12). Domain [0, 12].
  int ipopt_print_level = 0;

  bool IsValid(std::string* error) const;
};

struct MinCurvatureResult {
  enum class Status { kConverged, kMaxIterations, kFailed };
  Status status = Status::kFailed;
  std::string message;
  /// The track with its reference line replaced by the smoothed, resampled one (widths, bank and
  /// elevation along it); the raceline's point i is offset from its point i.
  Track track;
  std::vector<double> alpha_m;      ///< offset along the reference's left normal
  Polyline path;                    ///< raceline points in W
  std::vector<double> kappa_radpm;  ///< discrete curvature of the raceline
  double kappa_max_centre_radpm = 0.0;     ///< input centre line, resampled, not smoothed
  double kappa_max_reference_radpm = 0.0;  ///< after smoothing
  double kappa_max_raceline_radpm = 0.0;
  double curvature_cost_reference = 0.0;   ///< sum kappa^2 ds of the smoothed reference [1/m]
  double curvature_cost_raceline = 0.0;
  int iterations = 0;
  int ipopt_iterations = 0;

  std::string BriefReport() const;
};

/// Computes the raceline. Setup code: throws std::runtime_error on invalid options or a track the
/// smoothing pushes off itself; solver trouble is reported in the result's status.
MinCurvatureResult OptimizeMinCurvature(const Track& track, const MinCurvatureOptions& options);

/// Gradient of the discrete curvature kappa_i with respect to the offsets alpha_{i-1}, alpha_i,
/// alpha_{i+1} of p = r + alpha n (exposed for the finite-difference test).
void CurvatureGradient(const Vec2& p_prev, const Vec2& p, const Vec2& p_next, const Vec2& n_prev, const Vec2& n,
                       const Vec2& n_next, double* kappa, double grad[3]);

}  // namespace chicane::planning
