#pragma once
// Plane-geometry helpers shared by the track loaders, the raceline optimiser and the tests:
// polylines in the track frame W, closed (the last point connects to the first) or open.

#include <Eigen/Core>

#include <vector>

namespace chicane::planning {

using Vec2 = Eigen::Vector2d;
using Polyline = std::vector<Vec2>;

/// Index i wrapped into [0, n) (closed polylines).
inline int WrapIndex(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}

/// Angle wrapped into (-pi, pi].
double WrapAngle(double a_rad);

/// Signed area (positive when the points run counter-clockwise) [m^2].
double SignedArea(const Polyline& p);

/// Length of the polyline, including the closing segment if closed [m].
double PolylineLength(const Polyline& p, bool closed);

/// Cumulative arc length at each vertex, s[0] = 0 [m].
std::vector<double> CumulativeLength(const Polyline& p);

/// True if segments [a, b] and [c, d] intersect (touching counts).
bool SegmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

/// A pair of crossing segments: the index of each segment's first vertex, or -1 if none.
struct Crossing {
  int first = -1;
  int second = -1;
  bool found() const { return first >= 0; }
};

/// First pair of non-adjacent segments of one polyline that intersect.
Crossing FindSelfCrossing(const Polyline& p, bool closed);
/// First pair of segments, one from each polyline, that intersect.
Crossing FindMutualCrossing(const Polyline& a, const Polyline& b, bool closed);

/// Euclidean distance from q to the polyline [m].
double DistanceToPolyline(const Vec2& q, const Polyline& p, bool closed);

/// Smallest t > 0 such that origin + t * dir lies on the polyline, or a negative value if the ray
/// does not meet it within max_t.
double RayPolylineHit(const Vec2& origin, const Vec2& dir, const Polyline& p, bool closed, double max_t);

/// Point-in-polygon by the crossing number (the polygon is the closed polyline).
bool PointInPolygon(const Vec2& q, const Polyline& polygon);

/// Resamples the polyline at (nearly) equal arc-length steps no longer than step_m; closed
/// polylines get an integer number of equal steps around the loop. Linear interpolation.
Polyline ResampleEqualSteps(const Polyline& p, bool closed, double step_m);

/// Smooths by a Gaussian kernel of standard deviation sigma_m along the arc length (wrapping on
/// closed polylines, shrinking the kernel at the ends of open ones, which keeps both end points).
/// Assumes nearly equal steps (call ResampleEqualSteps first).
Polyline SmoothGaussian(const Polyline& p, bool closed, double sigma_m);

/// Discrete curvature at each vertex from central differences in the index,
/// kappa = (x' y'' - y' x'') / (x'^2 + y'^2)^(3/2), positive to the left. Exact for points on a circle
/// at equal steps up to O(step^2). Open polylines get the neighbour's value at the ends.
std::vector<double> DiscreteCurvature(const Polyline& p, bool closed);

/// Unit tangent (central difference) and left normal at each vertex.
void TangentsAndNormals(const Polyline& p, bool closed, std::vector<Vec2>* tangents, std::vector<Vec2>* normals);

}  // namespace chicane::planning
