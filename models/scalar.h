#pragma once
// Scalar helpers that let one model source serve double and Eigen's AutoDiffScalar alike.
// Branches decide on the value only; derivatives flow through the branch taken.

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <cmath>

namespace chicane::models {

/// The AutoDiff scalar used for Jacobians: a fixed-size derivative vector of N directions.
template <int N>
using AutoDiff = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

inline double ValueOf(double x) { return x; }
template <typename Der>
double ValueOf(const Eigen::AutoDiffScalar<Der>& x) {
  return ValueOf(x.value());  // recursive, so nested AutoDiff (second derivatives) reduces to double
}

namespace math {

using std::atan2;
using std::cos;
using std::sin;
using std::sqrt;
using std::tan;
using std::tanh;

inline double atan(double x) { return std::atan(x); }
/// Eigen 3.4's AutoDiffScalar has no atan; atan2(x, 1) carries the same derivative 1/(1+x^2).
template <typename Der>
Eigen::AutoDiffScalar<Der> atan(const Eigen::AutoDiffScalar<Der>& x) {
  using Real = typename Eigen::AutoDiffScalar<Der>::Real;
  const Real& v = x.value();
  // Recursing through math::atan lets the value itself be an AutoDiff (nested second derivatives).
  Eigen::AutoDiffScalar<Der> r(math::atan(v), x.derivatives() * Real(1.0 / (1.0 + v * v)));
  return r;
}

/// tanh with the derivative written as 1 - tanh^2: Eigen's AutoDiff uses 1/cosh^2, whose own
/// derivative is inf/inf = NaN at large arguments, which breaks nested (second-order) AutoDiff.
inline double Tanh(double x) { return std::tanh(x); }
template <typename Der>
Eigen::AutoDiffScalar<Der> Tanh(const Eigen::AutoDiffScalar<Der>& x) {
  using Real = typename Eigen::AutoDiffScalar<Der>::Real;
  const Real t = math::Tanh(Real(x.value()));
  Eigen::AutoDiffScalar<Der> r(t, x.derivatives() * Real(1.0 - t * t));
  return r;
}

/// Clamp to [lo, hi] deciding on the value: outside the interval the derivative is zero.
template <typename T>
T Clamp(const T& x, double lo, double hi) {
  if (ValueOf(x) < lo) return T(lo);
  if (ValueOf(x) > hi) return T(hi);
  return x;
}
/// Clamp with scalar-typed bounds (the derivative follows whichever of x, lo, hi is returned).
template <typename T>
T ClampBetween(const T& x, const T& lo, const T& hi) {
  if (ValueOf(x) < ValueOf(lo)) return lo;
  if (ValueOf(x) > ValueOf(hi)) return hi;
  return x;
}
template <typename T>
T Max(const T& a, double b) {
  return ValueOf(a) >= b ? a : T(b);
}
template <typename T>
T Min(const T& a, double b) {
  return ValueOf(a) <= b ? a : T(b);
}
template <typename T>
T Abs(const T& a) {
  return ValueOf(a) >= 0.0 ? a : T(-a);
}

/// C1 smoothstep of (x - lo) / (hi - lo) on [0, 1].
template <typename T>
T SmoothStep(const T& x, double lo, double hi) {
  const T s = Clamp(T((x - lo) / (hi - lo)), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace math
}  // namespace chicane::models

// The second-order forward scalar (value, gradient, Hessian) for exact Hessians; declared with
// the other scalars so its math:: overloads are visible wherever the model's templates are.
#include "models/second_order.h"
