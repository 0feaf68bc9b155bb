#pragma once
// LocalPath: what the online planner hands the controllers each cycle. Fixed capacity, no
// allocation. Points are in the vehicle frame B at the time of the pose used (x forward, y left).

#include <array>
#include <cstdint>

namespace chicane::planning {

struct PathPoint {
  double x_m = 0.0;          ///< in B
  double y_m = 0.0;          ///< in B
  double psi_rad = 0.0;      ///< path heading relative to the vehicle's heading
  double s_m = 0.0;          ///< arc length along the raceline (wraps on closed tracks)
  double kappa_radpm = 0.0;  ///< raceline curvature, positive to the left
  double v_ref_mps = 0.0;    ///< speed reference after every cap (flags, remote, stop ramps)
  double t_s = 0.0;          ///< time offset from the first point along the speed profile
  double bank_rad = 0.0;     ///< road bank, positive when the road's right side is higher
  double x_world_m = 0.0;    ///< the same point in W
  double y_world_m = 0.0;
  double psi_world_rad = 0.0;
};

enum class PathStatus : std::uint8_t {
  kOk,
  kNoPath,             ///< no raceline loaded or projection failed
  kLocalizationStale,  ///< localization older than the timeout: the path brings the car to a stop
  kStopping,           ///< a stop was requested (red flag, stop request): ramp to zero
  kRecovered,          ///< projection fell back to a global search this cycle
};

struct LocalPath {
  static constexpr int kCapacity = 256;
  std::array<PathPoint, kCapacity> points{};
  int size = 0;
  double t_s = 0.0;          ///< time of the pose used
  double cross_track_error_m = 0.0;  ///< signed lateral offset of the car from the raceline (left +)
  double heading_error_rad = 0.0;    ///< car heading minus raceline heading at the projection
  double s_m = 0.0;          ///< projection of the car on the raceline
  int raceline_index = 0;    ///< active raceline
  PathStatus status = PathStatus::kNoPath;
};

}  // namespace chicane::planning
