#include "planning/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace chicane::planning {
namespace {

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

int Orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double v = Cross(b - a, c - a);
  const double scale = (b - a).norm() * (c - a).norm();
  if (std::abs(v) <= 1e-12 * scale) return 0;
  return v > 0.0 ? 1 : -1;
}

bool OnSegment(const Vec2& a, const Vec2& b, const Vec2& q) {
  return q.x() <= std::max(a.x(), b.x()) && q.x() >= std::min(a.x(), b.x()) &&
         q.y() <= std::max(a.y(), b.y()) && q.y() >= std::min(a.y(), b.y());
}

struct Box {
  double x0, x1, y0, y1;
};
Box SegmentBox(const Vec2& a, const Vec2& b) {
  return {std::min(a.x(), b.x()), std::max(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.y(), b.y())};
}
bool Overlap(const Box& p, const Box& q) {
  return p.x0 <= q.x1 && q.x0 <= p.x1 && p.y0 <= q.y1 && q.y0 <= p.y1;
}

/// Squared distance from q to segment [a, b] (plain doubles: this is the hot loop of the
/// distance and width queries, also in unoptimised sanitizer builds).
double PointSegmentDistance2(double qx, double qy, double ax, double ay, double bx, double by) {
  const double ex = bx - ax, ey = by - ay;
  const double len2 = ex * ex + ey * ey;
  double t = len2 > 0.0 ? ((qx - ax) * ex + (qy - ay) * ey) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = ax + t * ex - qx, dy = ay + t * ey - qy;
  return dx * dx + dy * dy;
}

int NumSegments(const Polyline& p, bool closed) {
  const int n = static_cast<int>(p.size());
  return closed ? n : n - 1;
}

}  // namespace

double WrapAngle(double a_rad) {
  constexpr double kPi = std::numbers::pi;
  double r = std::fmod(a_rad + kPi, 2.0 * kPi);
  if (r <= 0.0) r += 2.0 * kPi;
  return r - kPi;
}

double SignedArea(const Polyline& p) {
  double a = 0.0;
  const int n = static_cast<int>(p.size());
  for (int i = 0; i < n; ++i) a += Cross(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(WrapIndex(i + 1, n))]);
  return 0.5 * a;
}

double PolylineLength(const Polyline& p, bool closed) {
  double s = 0.0;
  const int n = static_cast<int>(p.size());
  for (int i = 0; i < NumSegments(p, closed); ++i) {
    s += (p[static_cast<std::size_t>(WrapIndex(i + 1, n))] - p[static_cast<std::size_t>(i)]).norm();
  }
  return s;
}

std::vector<double> CumulativeLength(const Polyline& p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  return s;
}

bool SegmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = Orientation(a, b, c);
  const int o2 = Orientation(a, b, d);
  const int o3 = Orientation(c, d, a);
  const int o4 = Orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && OnSegment(a, b, c)) return true;
  if (o2 == 0 && OnSegment(a, b, d)) return true;
  if (o3 == 0 && OnSegment(c, d, a)) return true;
  if (o4 == 0 && OnSegment(c, d, b)) return true;
  return false;
}

/// Segment boxes sorted by their left edge; a sweep in x then only pairs segments whose x ranges
/// overlap, instead of all n^2 pairs.
struct SortedBoxes {
  std::vector<Box> box;
  std::vector<int> order;  ///< segment indices by box x0
};
SortedBoxes SortBoxes(const Polyline& p, bool closed) {
  const int n = static_cast<int>(p.size());
  const int m = NumSegments(p, closed);
  SortedBoxes s;
  s.box.resize(static_cast<std::size_t>(std::max(m, 0)));
  s.order.resize(static_cast<std::size_t>(std::max(m, 0)));
  for (int i = 0; i < m; ++i) {
    s.box[static_cast<std::size_t>(i)] =
        SegmentBox(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(WrapIndex(i + 1, n))]);
    s.order[static_cast<std::size_t>(i)] = i;
  }
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
    return s.box[static_cast<std::size_t>(a)].x0 < s.box[static_cast<std::size_t>(b)].x0;
  });
  return s;
}

Crossing FindSelfCrossing(const Polyline& p, bool closed) {
  const int n = static_cast<int>(p.size());
  const int m = NumSegments(p, closed);
  const SortedBoxes sb = SortBoxes(p, closed);
  Crossing best;
  for (std::size_t a = 0; a < sb.order.size(); ++a) {
    const int i0 = sb.order[a];
    const Box& bi = sb.box[static_cast<std::size_t>(i0)];
    for (std::size_t b = a + 1; b < sb.order.size(); ++b) {
      const int j0 = sb.order[b];
      const Box& bj = sb.box[static_cast<std::size_t>(j0)];
      if (bj.x0 > bi.x1) break;
      const int i = std::min(i0, j0), j = std::max(i0, j0);
      if (j - i < 2) continue;                      // adjacent segments share a vertex
      if (closed && i == 0 && j == m - 1) continue;  // adjacent through the closing vertex
      if (!Overlap(bi, bj)) continue;
      if (SegmentsIntersect(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(WrapIndex(i + 1, n))],
                            p[static_cast<std::size_t>(j)], p[static_cast<std::size_t>(WrapIndex(j + 1, n))])) {
        if (!best.found() || i < best.first || (i == best.first && j < best.second)) best = {i, j};
      }
    }
  }
  return best;  // the first crossing in the polyline's order, for stable messages
}

Crossing FindMutualCrossing(const Polyline& a, const Polyline& b, bool closed) {
  const int na = static_cast<int>(a.size());
  const int nb = static_cast<int>(b.size());
  const SortedBoxes sa = SortBoxes(a, closed);
  const SortedBoxes sb = SortBoxes(b, closed);
  // A box of b overlapping [x0, x1] in x has its x0 in [x0 - (widest b box), x1].
  double widest = 0.0;
  std::vector<double> x0s;
  x0s.reserve(sb.order.size());
  for (int j : sb.order) {
    const Box& bj = sb.box[static_cast<std::size_t>(j)];
    widest = std::max(widest, bj.x1 - bj.x0);
    x0s.push_back(bj.x0);
  }
  Crossing best;
  for (int i : sa.order) {
    const Box& bi = sa.box[static_cast<std::size_t>(i)];
    const auto first = std::lower_bound(x0s.begin(), x0s.end(), bi.x0 - widest);
    for (auto it = first; it != x0s.end() && *it <= bi.x1; ++it) {
      const int j = sb.order[static_cast<std::size_t>(it - x0s.begin())];
      if (!Overlap(bi, sb.box[static_cast<std::size_t>(j)])) continue;
      if (SegmentsIntersect(a[static_cast<std::size_t>(i)], a[static_cast<std::size_t>(WrapIndex(i + 1, na))],
                            b[static_cast<std::size_t>(j)], b[static_cast<std::size_t>(WrapIndex(j + 1, nb))])) {
        if (!best.found() || i < best.first || (i == best.first && j < best.second)) best = {i, j};
      }
    }
  }
  return best;
}

double DistanceToPolyline(const Vec2& q, const Polyline& p, bool closed) {
  const int n = static_cast<int>(p.size());
  const double qx = q.x(), qy = q.y();
  double best2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < NumSegments(p, closed); ++i) {
    const Vec2& a = p[static_cast<std::size_t>(i)];
    const Vec2& b = p[static_cast<std::size_t>(WrapIndex(i + 1, n))];
    const double ax = a.x(), ay = a.y(), bx = b.x(), by = b.y();
    // Distance to the segment's box is a lower bound: skip boxes farther than the best so far.
    const double gx = std::max({std::min(ax, bx) - qx, 0.0, qx - std::max(ax, bx)});
    const double gy = std::max({std::min(ay, by) - qy, 0.0, qy - std::max(ay, by)});
    if (gx * gx + gy * gy >= best2) continue;
    best2 = std::min(best2, PointSegmentDistance2(qx, qy, ax, ay, bx, by));
  }
  return std::sqrt(best2);
}

double RayPolylineHit(const Vec2& origin, const Vec2& dir, const Polyline& p, bool closed, double max_t) {
  const int n = static_cast<int>(p.size());
  double best = -1.0;
  const double ox = origin.x(), oy = origin.y(), dx = dir.x(), dy = dir.y();
  const double reach = max_t * std::sqrt(dx * dx + dy * dy);
  for (int i = 0; i < NumSegments(p, closed); ++i) {
    const Vec2& a = p[static_cast<std::size_t>(i)];
    const Vec2& b = p[static_cast<std::size_t>(WrapIndex(i + 1, n))];
    const double ax = a.x(), ay = a.y(), ex = b.x() - ax, ey = b.y() - ay;
    const double rx = ax - ox, ry = ay - oy;
    const double lim = reach + std::abs(ex) + std::abs(ey);  // >= reach + |e|
    if (rx * rx + ry * ry > lim * lim) continue;
    // origin + t dir = a + u e  ->  [dir, -e] [t; u] = a - origin
    const double det = -dx * ey + dy * ex;
    if (std::abs(det) < 1e-14) continue;
    const double t = (-rx * ey + ry * ex) / det;
    const double u = (dx * ry - dy * rx) / det;
    if (t > 0.0 && t <= max_t && u >= -1e-12 && u <= 1.0 + 1e-12 && (best < 0.0 || t < best)) best = t;
  }
  return best;
}

bool PointInPolygon(const Vec2& q, const Polyline& polygon) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > q.y()) != (b.y() > q.y())) {
      const double x = (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x();
      if (q.x() < x) inside = !inside;
    }
  }
  return inside;
}

Polyline ResampleEqualSteps(const Polyline& p, bool closed, double step_m) {
  Polyline loop = p;
  if (closed) loop.push_back(p.front());
  const std::vector<double> s = CumulativeLength(loop);
  const double total = s.back();
  const int segments = std::max(1, static_cast<int>(std::ceil(total / step_m - 1e-9)));
  const double ds = total / segments;
  const int count = closed ? segments : segments + 1;
  Polyline out;
  out.reserve(static_cast<std::size_t>(count));
  std::size_t k = 0;
  for (int i = 0; i < count; ++i) {
    const double si = std::min(i * ds, total);
    while (k + 2 < s.size() && s[k + 1] < si) ++k;
    const double len = s[k + 1] - s[k];
    const double u = len > 0.0 ? std::clamp((si - s[k]) / len, 0.0, 1.0) : 0.0;
    out.push_back(loop[k] + u * (loop[k + 1] - loop[k]));
  }
  return out;
}

Polyline SmoothGaussian(const Polyline& p, bool closed, double sigma_m) {
  const int n = static_cast<int>(p.size());
  if (sigma_m <= 0.0 || n < 3) return p;
  const double step = PolylineLength(p, closed) / (closed ? n : n - 1);
  const double sigma_pts = sigma_m / step;
  int half = static_cast<int>(std::ceil(3.0 * sigma_pts));
  if (closed) half = std::min(half, (n - 1) / 2);
  std::vector<double> w(static_cast<std::size_t>(half + 1));
  for (int k = 0; k <= half; ++k) w[static_cast<std::size_t>(k)] = std::exp(-0.5 * (k / sigma_pts) * (k / sigma_pts));
  Polyline out(p.size());
  for (int i = 0; i < n; ++i) {
    int h = half;
    if (!closed) h = std::min({half, i, n - 1 - i});  // symmetric window keeps the ends fixed
    Vec2 acc = Vec2::Zero();
    double wsum = 0.0;
    for (int k = -h; k <= h; ++k) {
      const int j = closed ? WrapIndex(i + k, n) : i + k;
      const double wk = w[static_cast<std::size_t>(std::abs(k))];
      acc += wk * p[static_cast<std::size_t>(j)];
      wsum += wk;
    }
    out[static_cast<std::size_t>(i)] = acc / wsum;
  }
  return out;
}

std::vector<double> DiscreteCurvature(const Polyline& p, bool closed) {
  const int n = static_cast<int>(p.size());
  std::vector<double> k(p.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    if (!closed && (i == 0 || i == n - 1)) continue;
    const Vec2& a = p[static_cast<std::size_t>(WrapIndex(i - 1, n))];
    const Vec2& b = p[static_cast<std::size_t>(i)];
    const Vec2& c = p[static_cast<std::size_t>(WrapIndex(i + 1, n))];
    const Vec2 d1 = 0.5 * (c - a);
    const Vec2 d2 = c - 2.0 * b + a;
    const double den = std::pow(d1.squaredNorm(), 1.5);
    k[static_cast<std::size_t>(i)] = den > 0.0 ? Cross(d1, d2) / den : 0.0;
  }
  if (!closed && n >= 3) {
    k.front() = k[1];
    k.back() = k[static_cast<std::size_t>(n - 2)];
  }
  return k;
}

void TangentsAndNormals(const Polyline& p, bool closed, std::vector<Vec2>* tangents, std::vector<Vec2>* normals) {
  const int n = static_cast<int>(p.size());
  tangents->assign(p.size(), Vec2::UnitX());
  normals->assign(p.size(), Vec2::UnitY());
  for (int i = 0; i < n; ++i) {
    int a = i - 1;
    int b = i + 1;
    if (closed) {
      a = WrapIndex(a, n);
      b = WrapIndex(b, n);
    } else {
      a = std::max(a, 0);
      b = std::min(b, n - 1);
    }
    Vec2 t = p[static_cast<std::size_t>(b)] - p[static_cast<std::size_t>(a)];
    const double len = t.norm();
    if (len > 0.0) t /= len;
    (*tangents)[static_cast<std::size_t>(i)] = t;
    (*normals)[static_cast<std::size_t>(i)] = Vec2(-t.y(), t.x());
  }
}

}  // namespace chicane::planning
