#pragma once
// SecondOrder<K>: a forward-mode scalar that carries, besides its value, the gradient and the
// Hessian (packed lower triangle, K (K + 1) / 2 entries) with respect to K seeded variables.
// The model's templated code runs on it unchanged (arithmetic, the math functions the model uses,
// ValueOf for value-decided branches). It computes the same exact second derivatives as nested
// forward AutoDiff (AutoDiff<AutoDiff<K>>) but stores each mixed partial once and runs without
// expression templates: about K^2 / 2 multiply-adds per product instead of ~2 K^2 with Eigen's
// nested temporaries. Used by the MPC for the exact Hessian of the Lagrangian.
//
// Rules: a value built from a double is a constant (zero gradient and Hessian, flagged so that
// products with it cost O(K^2 / 2) multiplications of one operand only); Variable() seeds one
// direction. Functions are applied by the chain rule
//   f(a): g = f'(a) g_a,  H = f'(a) H_a + f''(a) g_a g_a'.

#include <Eigen/Core>

#include <cmath>

namespace chicane::models {

template <int K>
class SecondOrder {
 public:
  static_assert(K >= 1, "at least one direction");
  static constexpr int kNumHess = K * (K + 1) / 2;

  SecondOrder() : g_{}, h_{} {}
  SecondOrder(double c) : v_(c), g_{}, h_{} {}  // NOLINT(google-explicit-constructor): constants mix freely

  /// Variable i (0 <= i < K) with value v and derivative `scale` along direction i.
  static SecondOrder Variable(double v, int i, double scale = 1.0) {
    SecondOrder x(v);
    x.active_ = true;
    x.g_[i] = scale;
    return x;
  }

  double value() const { return v_; }
  double gradient(int i) const { return g_[i]; }
  /// d^2 / (d_i d_j), either order.
  double hessian(int i, int j) const { return i >= j ? h_[Tri(i, j)] : h_[Tri(j, i)]; }
  /// Packed lower triangle, row-major: (0,0), (1,0), (1,1), (2,0), ...
  const double* packed_hessian() const { return h_; }
  bool active() const { return active_; }

  static constexpr int Tri(int i, int j) { return i * (i + 1) / 2 + j; }

 private:
  struct Uninitialised {};
  /// An active result whose gradient and Hessian the caller writes in full.
  SecondOrder(double v, Uninitialised) : v_(v), active_(true) {}  // NOLINT(cppcoreguidelines-pro-type-member-init)

 public:

  // --- arithmetic -------------------------------------------------------------------------------
  friend SecondOrder operator+(const SecondOrder& a, const SecondOrder& b) {
    if (!b.active_) return a + b.v_;
    if (!a.active_) return b + a.v_;
    SecondOrder r(a.v_ + b.v_, Uninitialised{});
    for (int i = 0; i < K; ++i) r.g_[i] = a.g_[i] + b.g_[i];
    for (int p = 0; p < kNumHess; ++p) r.h_[p] = a.h_[p] + b.h_[p];
    return r;
  }
  friend SecondOrder operator+(const SecondOrder& a, double b) {
    SecondOrder r = a;
    r.v_ += b;
    return r;
  }
  friend SecondOrder operator+(double a, const SecondOrder& b) { return b + a; }

  friend SecondOrder operator-(const SecondOrder& a) {
    SecondOrder r = a;
    r.v_ = -r.v_;
    if (r.active_) {
      for (int i = 0; i < K; ++i) r.g_[i] = -r.g_[i];
      for (int p = 0; p < kNumHess; ++p) r.h_[p] = -r.h_[p];
    }
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a, const SecondOrder& b) {
    if (!b.active_) return a - b.v_;
    if (!a.active_) return (-b) + a.v_;
    SecondOrder r(a.v_ - b.v_, Uninitialised{});
    for (int i = 0; i < K; ++i) r.g_[i] = a.g_[i] - b.g_[i];
    for (int p = 0; p < kNumHess; ++p) r.h_[p] = a.h_[p] - b.h_[p];
    return r;
  }
  friend SecondOrder operator-(const SecondOrder& a, double b) {
    SecondOrder r = a;
    r.v_ -= b;
    return r;
  }
  friend SecondOrder operator-(double a, const SecondOrder& b) { return (-b) + a; }

  friend SecondOrder operator*(const SecondOrder& a, double b) {
    if (!a.active_ || b == 0.0) return SecondOrder(a.v_ * b);
    SecondOrder r(a.v_ * b, Uninitialised{});
    for (int i = 0; i < K; ++i) r.g_[i] = a.g_[i] * b;
    for (int p = 0; p < kNumHess; ++p) r.h_[p] = a.h_[p] * b;
    return r;
  }
  friend SecondOrder operator*(double a, const SecondOrder& b) { return b * a; }
  friend SecondOrder operator*(const SecondOrder& a, const SecondOrder& b) {
    if (!b.active_) return a * b.v_;
    if (!a.active_) return b * a.v_;
    SecondOrder r(a.v_ * b.v_, Uninitialised{});
    for (int i = 0; i < K; ++i) r.g_[i] = a.v_ * b.g_[i] + b.v_ * a.g_[i];
    int p = 0;
    for (int i = 0; i < K; ++i) {
      const double ai = a.g_[i], bi = b.g_[i];
      for (int j = 0; j <= i; ++j, ++p) r.h_[p] = a.v_ * b.h_[p] + b.v_ * a.h_[p] + ai * b.g_[j] + bi * a.g_[j];
    }
    return r;
  }

  friend SecondOrder operator/(const SecondOrder& a, double b) { return a * (1.0 / b); }
  friend SecondOrder operator/(double a, const SecondOrder& b) {
    const double inv = 1.0 / b.v_;
    return Apply(b, a * inv, -a * inv * inv, 2.0 * a * inv * inv * inv);
  }
  friend SecondOrder operator/(const SecondOrder& a, const SecondOrder& b) {
    if (!b.active_) return a * (1.0 / b.v_);
    if (!a.active_) return a.v_ / b;
    // c = a / b:  c' = (a' - c b') / b,  c'' = (a'' - c b'' - (c' b'^T + b' c'^T)) / b.
    const double inv = 1.0 / b.v_;
    SecondOrder r(a.v_ * inv, Uninitialised{});
    for (int i = 0; i < K; ++i) r.g_[i] = (a.g_[i] - r.v_ * b.g_[i]) * inv;
    int p = 0;
    for (int i = 0; i < K; ++i) {
      const double ci = r.g_[i], bi = b.g_[i];
      for (int j = 0; j <= i; ++j, ++p)
        r.h_[p] = (a.h_[p] - r.v_ * b.h_[p] - (ci * b.g_[j] + bi * r.g_[j])) * inv;
    }
    return r;
  }

  SecondOrder& operator+=(const SecondOrder& b) { return *this = *this + b; }
  SecondOrder& operator-=(const SecondOrder& b) { return *this = *this - b; }
  SecondOrder& operator*=(const SecondOrder& b) { return *this = *this * b; }
  SecondOrder& operator/=(const SecondOrder& b) { return *this = *this / b; }
  SecondOrder& operator+=(double b) {
    v_ += b;
    return *this;
  }
  SecondOrder& operator-=(double b) {
    v_ -= b;
    return *this;
  }
  SecondOrder& operator*=(double b) { return *this = *this * b; }
  SecondOrder& operator/=(double b) { return *this = *this * (1.0 / b); }

  /// f(a) with value f0 = f(a), first derivative f1 = f'(a), second f2 = f''(a).
  static SecondOrder Apply(const SecondOrder& a, double f0, double f1, double f2) {
    if (!a.active_) return SecondOrder(f0);
    SecondOrder r(f0, Uninitialised{});
    for (int i = 0; i < K; ++i) r.g_[i] = f1 * a.g_[i];
    int p = 0;
    for (int i = 0; i < K; ++i) {
      const double fi = f2 * a.g_[i];
      for (int j = 0; j <= i; ++j, ++p) r.h_[p] = f1 * a.h_[p] + fi * a.g_[j];
    }
    return r;
  }

 private:
  double v_ = 0.0;
  bool active_ = false;  ///< false: gradient and Hessian are zero (a constant)
  // Zero unless active_; the Uninitialised constructor leaves them for the caller to fill.
  double g_[K];
  double h_[kNumHess];
};

template <int K>
double ValueOf(const SecondOrder<K>& x) {
  return x.value();
}

// Functions found by argument-dependent lookup next to `using std::sin;` etc. in the model.
template <int K>
SecondOrder<K> sin(const SecondOrder<K>& a) {
  const double s = std::sin(a.value()), c = std::cos(a.value());
  return SecondOrder<K>::Apply(a, s, c, -s);
}
template <int K>
SecondOrder<K> cos(const SecondOrder<K>& a) {
  const double s = std::sin(a.value()), c = std::cos(a.value());
  return SecondOrder<K>::Apply(a, c, -s, -c);
}
template <int K>
SecondOrder<K> tan(const SecondOrder<K>& a) {
  const double t = std::tan(a.value());
  const double d = 1.0 + t * t;  // sec^2
  return SecondOrder<K>::Apply(a, t, d, 2.0 * t * d);
}
template <int K>
SecondOrder<K> sqrt(const SecondOrder<K>& a) {
  const double s = std::sqrt(a.value());
  return SecondOrder<K>::Apply(a, s, 0.5 / s, -0.25 / (s * a.value()));
}
template <int K>
SecondOrder<K> exp(const SecondOrder<K>& a) {
  const double e = std::exp(a.value());
  return SecondOrder<K>::Apply(a, e, e, e);
}
template <int K>
SecondOrder<K> tanh(const SecondOrder<K>& a) {
  const double t = std::tanh(a.value());
  const double d = 1.0 - t * t;
  return SecondOrder<K>::Apply(a, t, d, -2.0 * t * d);
}
template <int K>
SecondOrder<K> atan(const SecondOrder<K>& a) {
  const double v = a.value();
  const double d = 1.0 / (1.0 + v * v);
  return SecondOrder<K>::Apply(a, std::atan(v), d, -2.0 * v * d * d);
}

namespace math {
// The model calls these qualified (math::atan, math::Tanh), so they are declared here too.
template <int K>
SecondOrder<K> atan(const SecondOrder<K>& a) {
  return models::atan(a);
}
template <int K>
SecondOrder<K> Tanh(const SecondOrder<K>& a) {
  return models::tanh(a);
}
}  // namespace math

}  // namespace chicane::models

namespace Eigen {
template <int K>
struct NumTraits<chicane::models::SecondOrder<K>> : GenericNumTraits<double> {
  using Real = chicane::models::SecondOrder<K>;
  using NonInteger = chicane::models::SecondOrder<K>;
  using Nested = chicane::models::SecondOrder<K>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1 + K + K * (K + 1) / 2,
    AddCost = 1 + K + K * (K + 1) / 2,
    MulCost = 3 * (1 + K + K * (K + 1) / 2)
  };
};
}  // namespace Eigen
