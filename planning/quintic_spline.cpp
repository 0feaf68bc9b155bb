#include "planning/quintic_spline.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chicane::planning {
namespace {

/// Quintic Hermite on t in [0, 1]: coefficients c_0..c_5 of t^k as a linear map of
/// (p0, p1, h d0, h d1, h^2 s0, h^2 s1), with d and s the first and second derivative in u.
Eigen::Matrix<double, 6, 6> HermiteMap() {
  Eigen::Matrix<double, 6, 6> m;
  //        p0     p1    hd0   hd1  h2s0  h2s1
  m << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0,       // c0
      0.0, 0.0, 1.0, 0.0, 0.0, 0.0,        // c1
      0.0, 0.0, 0.0, 0.0, 0.5, 0.0,        // c2
      -10.0, 10.0, -6.0, -4.0, -1.5, 0.5,  // c3
      15.0, -15.0, 8.0, 7.0, 1.5, -1.0,    // c4
      -6.0, 6.0, -3.0, -3.0, -0.5, 0.5;    // c5
  return m;
}

}  // namespace

ClosedQuinticSpline::ClosedQuinticSpline(const Raceline& r) {
  if (!r.closed) throw std::runtime_error(r.source + ": the online planner needs a closed raceline");
  const int n = static_cast<int>(r.points.size());
  if (n < 5) throw std::runtime_error(r.source + ": a raceline spline needs at least 5 points");
  u_.resize(static_cast<std::size_t>(n));
  h_.resize(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector2d> p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    p[static_cast<std::size_t>(i)] = Eigen::Vector2d(r.points[static_cast<std::size_t>(i)].x_m, r.points[static_cast<std::size_t>(i)].y_m);
    v_.push_back(r.points[static_cast<std::size_t>(i)].v_ref_mps);
    bank_.push_back(r.points[static_cast<std::size_t>(i)].bank_rad);
  }
  double u = 0.0;
  for (int i = 0; i < n; ++i) {
    const double h = (p[static_cast<std::size_t>((i + 1) % n)] - p[static_cast<std::size_t>(i)]).norm();
    if (!(h > 1e-6)) throw std::runtime_error(r.source + ": repeated raceline point " + std::to_string(i));
    u_[static_cast<std::size_t>(i)] = u;
    h_[static_cast<std::size_t>(i)] = h;
    u += h;
  }
  length_ = u;
  max_v_ = *std::max_element(v_.begin(), v_.end());

  // Unknowns per knot j: D_j = d_j and S_j = s_j (first and second derivative in u), both
  // coordinates solved together (two right-hand sides). At knot i, segment a = i - 1 ends and
  // segment b = i starts; the third and fourth derivatives must agree:
  //   (d^k p_a / dt^k)(1) / h_a^k = (d^k p_b / dt^k)(0) / h_b^k,  k = 3, 4.
  const Eigen::Matrix<double, 6, 6> M = HermiteMap();
  // k-th t-derivative at t = 1 and t = 0 as rows over c_0..c_5.
  Eigen::Matrix<double, 1, 6> d3_end, d3_start, d4_end, d4_start;
  d3_end << 0, 0, 0, 6, 24, 60;
  d3_start << 0, 0, 0, 6, 0, 0;
  d4_end << 0, 0, 0, 0, 24, 120;
  d4_start << 0, 0, 0, 0, 24, 0;
  const Eigen::Matrix<double, 1, 6> e3 = d3_end * M, s3 = d3_start * M, e4 = d4_end * M, s4 = d4_start * M;
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(2 * n, 2);
  auto col_d = [&](int j) { return 2 * WrapIndex(j, n); };
  auto col_s = [&](int j) { return 2 * WrapIndex(j, n) + 1; };
  for (int i = 0; i < n; ++i) {
    const int a = WrapIndex(i - 1, n);
    const double ha = h_[static_cast<std::size_t>(a)];
    const double hb = h_[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& pa0 = p[static_cast<std::size_t>(a)];
    const Eigen::Vector2d& pi = p[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& pb1 = p[static_cast<std::size_t>((i + 1) % n)];
    for (int k = 0; k < 2; ++k) {
      const Eigen::Matrix<double, 1, 6>& end = k == 0 ? e3 : e4;
      const Eigen::Matrix<double, 1, 6>& start = k == 0 ? s3 : s4;
      const double sa = 1.0 / std::pow(ha, 3 + k);
      const double sb = 1.0 / std::pow(hb, 3 + k);
      const int row = 2 * i + k;
      // Segment a: (p_{i-1}, p_i, ha d_{i-1}, ha d_i, ha^2 s_{i-1}, ha^2 s_i); segment b: (p_i, p_{i+1}, ...).
      trip.emplace_back(row, col_d(i - 1), sa * end(2) * ha);
      trip.emplace_back(row, col_d(i), sa * end(3) * ha - sb * start(2) * hb);
      trip.emplace_back(row, col_s(i - 1), sa * end(4) * ha * ha);
      trip.emplace_back(row, col_s(i), sa * end(5) * ha * ha - sb * start(4) * hb * hb);
      trip.emplace_back(row, col_d(i + 1), -sb * start(3) * hb);
      trip.emplace_back(row, col_s(i + 1), -sb * start(5) * hb * hb);
      const Eigen::Vector2d known = sa * (end(0) * pa0 + end(1) * pi) - sb * (start(0) * pi + start(1) * pb1);
      rhs(row, 0) = -known.x();
      rhs(row, 1) = -known.y();
    }
  }
  Eigen::SparseMatrix<double> A(2 * n, 2 * n);
  A.setFromTriplets(trip.begin(), trip.end());  // duplicates (small n) are summed
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) throw std::runtime_error(r.source + ": quintic spline system is singular");
  const Eigen::MatrixXd sol = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !sol.allFinite()) {
    throw std::runtime_error(r.source + ": quintic spline solve failed");
  }
  c_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const double h = h_[static_cast<std::size_t>(i)];
    Eigen::Matrix<double, 6, 2> data;
    data.row(0) = p[static_cast<std::size_t>(i)].transpose();
    data.row(1) = p[static_cast<std::size_t>(j)].transpose();
    data.row(2) = h * sol.row(2 * i);
    data.row(3) = h * sol.row(2 * j);
    data.row(4) = h * h * sol.row(2 * i + 1);
    data.row(5) = h * h * sol.row(2 * j + 1);
    c_[static_cast<std::size_t>(i)] = (M * data).transpose();
  }
}

double ClosedQuinticSpline::Wrap(double u) const noexcept {
  double w = std::fmod(u, length_);
  if (w < 0.0) w += length_;
  if (w >= length_) w = 0.0;
  return w;
}

int ClosedQuinticSpline::FindSegment(double u, int hint) const noexcept {
  const int n = num_segments();
  if (hint >= 0 && hint < n) {
    // Walk from the hint: the planner moves a few segments per cycle at most.
    for (int step = 0; step < 8; ++step) {
      const double lo = u_[static_cast<std::size_t>(hint)];
      const double hi = hint + 1 < n ? u_[static_cast<std::size_t>(hint + 1)] : length_;
      if (u < lo) hint = hint == 0 ? n - 1 : hint - 1;
      else if (u >= hi) hint = hint + 1 == n ? 0 : hint + 1;
      else return hint;
    }
  }
  const auto it = std::upper_bound(u_.begin(), u_.end(), u);
  return std::max(0, static_cast<int>(it - u_.begin()) - 1);
}

Eigen::Vector2d ClosedQuinticSpline::Derivative(double u, int order, int* segment) const noexcept {
  const double w = Wrap(u);
  const int i = FindSegment(w, segment != nullptr ? *segment : -1);
  if (segment != nullptr) *segment = i;
  const double h = h_[static_cast<std::size_t>(i)];
  const double t = (w - u_[static_cast<std::size_t>(i)]) / h;
  const Eigen::Matrix<double, 2, 6>& c = c_[static_cast<std::size_t>(i)];
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  // d^order/dt^order of sum c_k t^k, then divided by h^order.
  for (int k = 5; k >= order; --k) {
    double f = 1.0;
    for (int m = 0; m < order; ++m) f *= (k - m);
    r = r * t + f * c.col(k);
  }
  return r / std::pow(h, order);
}

SplineSample ClosedQuinticSpline::Evaluate(double u, int* segment) const noexcept {
  const double w = Wrap(u);
  const int i = FindSegment(w, segment != nullptr ? *segment : -1);
  if (segment != nullptr) *segment = i;
  const double h = h_[static_cast<std::size_t>(i)];
  const double t = (w - u_[static_cast<std::size_t>(i)]) / h;
  const Eigen::Matrix<double, 2, 6>& c = c_[static_cast<std::size_t>(i)];
  const Eigen::Vector2d p = ((((c.col(5) * t + c.col(4)) * t + c.col(3)) * t + c.col(2)) * t + c.col(1)) * t + c.col(0);
  const Eigen::Vector2d d =
      (((5.0 * c.col(5) * t + 4.0 * c.col(4)) * t + 3.0 * c.col(3)) * t + 2.0 * c.col(2)) * t + c.col(1);
  const Eigen::Vector2d dd = ((20.0 * c.col(5) * t + 12.0 * c.col(4)) * t + 6.0 * c.col(3)) * t + 2.0 * c.col(2);
  SplineSample s;
  s.x_m = p.x();
  s.y_m = p.y();
  s.dx = d.x() / h;
  s.dy = d.y() / h;
  s.ddx = dd.x() / (h * h);
  s.ddy = dd.y() / (h * h);
  const double sp2 = s.dx * s.dx + s.dy * s.dy;
  s.kappa_radpm = (s.dx * s.ddy - s.dy * s.ddx) / (sp2 * std::sqrt(sp2));
  s.psi_rad = std::atan2(s.dy, s.dx);
  const std::size_t j = static_cast<std::size_t>(i + 1 == num_segments() ? 0 : i + 1);
  const std::size_t si = static_cast<std::size_t>(i);
  s.v_ref_mps = v_[si] + t * (v_[j] - v_[si]);
  s.bank_rad = bank_[si] + t * (bank_[j] - bank_[si]);
  return s;
}

}  // namespace chicane::planning
