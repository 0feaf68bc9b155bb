#include "experiments/ab/paired_stats.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace chicane::experiments {

namespace {

// Continued fraction of I_x(a, b) (the even/odd terms of the classical expansion), modified Lentz.
double BetaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 10000;
  constexpr double kEps = 1e-15;
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double md = static_cast<double>(m);
    const double m2 = 2.0 * md;
    double aa = md * (b - md) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + md) * (qab + md) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEps) return h;
  }
  throw std::runtime_error("RegularizedIncompleteBeta: continued fraction did not converge");
}

}  // namespace

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0))
    throw std::invalid_argument("RegularizedIncompleteBeta: need a > 0, b > 0, 0 <= x <= 1");
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  // x^a (1-x)^b / (a B(a, b)) in logs.
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                           b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

double StudentTCdf(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("StudentTCdf: dof must be > 0");
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return t > 0.0 ? 1.0 : 0.0;
  const double tail = 0.5 * RegularizedIncompleteBeta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double p, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("StudentTQuantile: dof must be > 0");
  if (!(p > 0.0) || !(p < 1.0)) throw std::invalid_argument("StudentTQuantile: p must be in (0, 1)");
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -StudentTQuantile(1.0 - p, dof);
  double lo = 0.0, hi = 1.0;
  while (StudentTCdf(hi, dof) < p) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e300) throw std::runtime_error("StudentTQuantile: no bracket");
  }
  for (int i = 0; i < 400 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (StudentTCdf(mid, dof) < p) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

PairedStats ComputePairedStats(const std::vector<double>& a, const std::vector<double>& b, double confidence) {
  if (a.size() != b.size()) throw std::invalid_argument("ComputePairedStats: a and b differ in length");
  if (!(confidence > 0.0) || !(confidence < 1.0))
    throw std::invalid_argument("ComputePairedStats: confidence must be in (0, 1)");
  PairedStats s;
  double sum_a = 0.0, sum_b = 0.0;
  std::vector<double> d;
  d.reserve(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) {
      ++s.pairs_missing;
      continue;
    }
    sum_a += a[k];
    sum_b += b[k];
    d.push_back(b[k] - a[k]);
  }
  s.pairs = static_cast<int>(d.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (s.pairs == 0) {
    s.mean_a = s.mean_b = s.mean_diff = s.sd_diff = s.t_quantile = s.ci_low = s.ci_high = nan;
    return s;
  }
  const double n = static_cast<double>(s.pairs);
  s.mean_a = sum_a / n;
  s.mean_b = sum_b / n;
  double sum_d = 0.0;
  for (double v : d) sum_d += v;
  s.mean_diff = sum_d / n;
  if (s.pairs < 2) {
    s.sd_diff = s.t_quantile = s.ci_low = s.ci_high = nan;
    return s;
  }
  double ss = 0.0;
  for (double v : d) ss += (v - s.mean_diff) * (v - s.mean_diff);
  s.sd_diff = std::sqrt(ss / (n - 1.0));
  s.t_quantile = StudentTQuantile(0.5 * (1.0 + confidence), n - 1.0);
  const double half = s.t_quantile * s.sd_diff / std::sqrt(n);
  s.ci_low = s.mean_diff - half;
  s.ci_high = s.mean_diff + half;
  s.significant = s.ci_low > 0.0 || s.ci_high < 0.0;
  return s;
}

}  // namespace chicane::experiments
