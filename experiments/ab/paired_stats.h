#pragma once
// Paired statistics for A/B comparisons of controllers on identical conditions (same seeds).
//
// For K pairs (a_k, b_k) the differences d_k = b_k - a_k have mean d̄ and sample standard
// deviation s = sqrt(sum (d_k - d̄)^2 / (K - 1)); the two-sided confidence interval at level c is
// d̄ ± t((1 + c)/2, K - 1) s / sqrt(K), with Student's t quantile for K - 1 degrees of freedom.
// The difference is "significant" when that interval excludes 0.

#include <string>
#include <vector>

namespace chicane::experiments {

/// Regularized incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1], by its continued
/// fraction (modified Lentz), using the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where the fraction
/// converges slowly. Accurate to about 1e-14. Throws std::invalid_argument outside the domain.
double RegularizedIncompleteBeta(double a, double b, double x);

/// Student's t cumulative distribution with `dof` > 0 degrees of freedom:
/// F(t) = 1 - I_{dof/(dof+t^2)}(dof/2, 1/2) / 2 for t >= 0, symmetric.
double StudentTCdf(double t, double dof);

/// Student's t quantile: the t with StudentTCdf(t, dof) = p, for p in (0, 1), found by bracketing
/// and bisection on the CDF to ~1e-12 relative. Throws std::invalid_argument outside the domain.
double StudentTQuantile(double p, double dof);

/// Paired comparison of one metric. Pairs where either value is not finite are not used (counted
/// in `pairs_missing`); with fewer than 2 pairs the interval is undefined (NaN) and not significant.
struct PairedStats {
  int pairs = 0;          ///< pairs used
  int pairs_missing = 0;  ///< pairs with a missing (non-finite) value on either side
  double mean_a = 0.0, mean_b = 0.0;
  double mean_diff = 0.0;   ///< mean of b - a
  double sd_diff = 0.0;     ///< sample standard deviation of b - a (K - 1 in the denominator)
  double t_quantile = 0.0;  ///< t((1 + confidence)/2, pairs - 1)
  double ci_low = 0.0, ci_high = 0.0;
  bool significant = false;  ///< the interval excludes 0
};

/// a and b must have the same length (seed k on both sides). confidence in (0, 1), default 0.95.
/// Throws std::invalid_argument on a length mismatch or a confidence outside (0, 1).
PairedStats ComputePairedStats(const std::vector<double>& a, const std::vector<double>& b,
                               double confidence = 0.95);

}  // namespace chicane::experiments
