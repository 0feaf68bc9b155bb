#include "experiments/ab/paired_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace chicane::experiments {
namespace {

TEST(IncompleteBetaTest, ClosedForms) {
  // I_x(1, 1) = x; I_x(a, 1) = x^a; I_x(1, b) = 1 - (1 - x)^b; I_x(a, b) = 1 - I_{1-x}(b, a).
  for (double x : {0.0, 0.01, 0.3, 0.5, 0.77, 0.999, 1.0}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 1.0, x), x, 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1.0, x), std::pow(x, 3.5), 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 2.5, x), 1.0 - std::pow(1.0 - x, 2.5), 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(2.0, 7.0, x), 1.0 - RegularizedIncompleteBeta(7.0, 2.0, 1.0 - x), 1e-13);
  }
  // I_x(2, 2) = 3x^2 - 2x^3.
  EXPECT_NEAR(RegularizedIncompleteBeta(2.0, 2.0, 0.3), 3 * 0.09 - 2 * 0.027, 1e-14);
  EXPECT_THROW(RegularizedIncompleteBeta(0.0, 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(RegularizedIncompleteBeta(1.0, 1.0, 1.5), std::invalid_argument);
}

TEST(StudentTTest, CdfClosedForms) {
  // dof 1 (Cauchy): 1/2 + atan(t)/pi; dof 2: 1/2 + t / (2 sqrt(2 + t^2)).
  for (double t : {-30.0, -2.0, -0.3, 0.0, 0.7, 4.0, 100.0}) {
    EXPECT_NEAR(StudentTCdf(t, 1.0), 0.5 + std::atan(t) / std::numbers::pi, 1e-13) << t;
    EXPECT_NEAR(StudentTCdf(t, 2.0), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)), 1e-13) << t;
  }
}

TEST(StudentTTest, QuantileKnownValues) {
  // Closed forms: dof 1 tan(pi (p - 1/2)); dof 2 (2p - 1) / sqrt(2 p (1 - p)).
  EXPECT_NEAR(StudentTQuantile(0.975, 1.0), std::tan(std::numbers::pi * 0.475), 1e-9);
  EXPECT_NEAR(StudentTQuantile(0.975, 2.0), 0.95 / std::sqrt(2.0 * 0.975 * 0.025), 1e-10);
  // Published table values (e.g. NIST/SEMATECH e-Handbook, table of t critical values).
  EXPECT_NEAR(StudentTQuantile(0.975, 1.0), 12.706, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.975, 4.0), 2.776, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.975, 9.0), 2.262, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.975, 29.0), 2.045, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.995, 10.0), 3.169, 5e-4);
  EXPECT_NEAR(StudentTQuantile(0.95, 5.0), 2.015, 5e-4);
  // Normal limit: z(0.975) = 1.959964, z(0.95) = 1.644854.
  EXPECT_NEAR(StudentTQuantile(0.975, 1e7), 1.959964, 1e-5);
  EXPECT_NEAR(StudentTQuantile(0.95, 1e7), 1.644854, 1e-5);
  // Symmetry and the inverse of the CDF.
  EXPECT_NEAR(StudentTQuantile(0.025, 4.0), -StudentTQuantile(0.975, 4.0), 1e-12);
  EXPECT_EQ(StudentTQuantile(0.5, 3.0), 0.0);
  for (double dof : {1.0, 3.0, 7.5, 40.0})
    for (double p : {0.6, 0.9, 0.999})
      EXPECT_NEAR(StudentTCdf(StudentTQuantile(p, dof), dof), p, 1e-12) << dof << " " << p;
  EXPECT_THROW(StudentTQuantile(1.0, 4.0), std::invalid_argument);
  EXPECT_THROW(StudentTQuantile(0.9, 0.0), std::invalid_argument);
}

TEST(PairedStatsTest, HandComputedSignificantCase) {
  // d = {1.1, 0.9, 1.2, 0.8, 1.0}: mean 1.0, sum of squares 0.10, sd sqrt(0.10 / 4) = 0.1581139,
  // standard error 0.1581139 / sqrt(5) = 0.0707107, t(0.975, 4) = 2.7764451 -> half width 0.1963243.
  const std::vector<double> a = {1.0, 2.0, 3.0, 4.0, 5.0};
  const std::vector<double> b = {2.1, 2.9, 4.2, 4.8, 6.0};
  const PairedStats s = ComputePairedStats(a, b);
  EXPECT_EQ(s.pairs, 5);
  EXPECT_EQ(s.pairs_missing, 0);
  EXPECT_NEAR(s.mean_a, 3.0, 1e-12);
  EXPECT_NEAR(s.mean_b, 4.0, 1e-12);
  EXPECT_NEAR(s.mean_diff, 1.0, 1e-12);
  EXPECT_NEAR(s.sd_diff, 0.15811388, 1e-8);
  EXPECT_NEAR(s.t_quantile, 2.77644511, 1e-7);
  EXPECT_NEAR(s.ci_low, 1.0 - 0.19632432, 1e-7);
  EXPECT_NEAR(s.ci_high, 1.0 + 0.19632432, 1e-7);
  EXPECT_TRUE(s.significant);
}

TEST(PairedStatsTest, HandComputedNotSignificantAndMissing) {
  // d = {1, -1, 2, -2} (the fifth pair is missing on side b): mean 0, sd sqrt(10 / 3) = 1.8257419,
  // t(0.975, 3) = 3.1824463, half width 3.1824463 * 1.8257419 / 2 = 2.905163.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> a = {0.0, 0.0, 0.0, 0.0, 1.0};
  const std::vector<double> b = {1.0, -1.0, 2.0, -2.0, nan};
  const PairedStats s = ComputePairedStats(a, b);
  EXPECT_EQ(s.pairs, 4);
  EXPECT_EQ(s.pairs_missing, 1);
  EXPECT_NEAR(s.mean_a, 0.0, 1e-15);
  EXPECT_NEAR(s.mean_diff, 0.0, 1e-15);
  EXPECT_NEAR(s.sd_diff, 1.82574186, 1e-8);
  EXPECT_NEAR(s.t_quantile, 3.18244631, 1e-7);
  EXPECT_NEAR(s.ci_high, 2.905163, 1e-5);
  EXPECT_NEAR(s.ci_low, -2.905163, 1e-5);
  EXPECT_FALSE(s.significant);
}

TEST(PairedStatsTest, IdenticalSidesAndTooFewPairs) {
  const std::vector<double> a = {0.3, 0.5, 0.2};
  const PairedStats same = ComputePairedStats(a, a);
  EXPECT_EQ(same.mean_diff, 0.0);
  EXPECT_EQ(same.sd_diff, 0.0);
  EXPECT_EQ(same.ci_low, 0.0);
  EXPECT_EQ(same.ci_high, 0.0);
  EXPECT_FALSE(same.significant);
  const PairedStats one = ComputePairedStats({1.0}, {3.0});
  EXPECT_EQ(one.pairs, 1);
  EXPECT_EQ(one.mean_diff, 2.0);
  EXPECT_TRUE(std::isnan(one.ci_low));
  EXPECT_FALSE(one.significant);
  EXPECT_THROW(ComputePairedStats({1.0, 2.0}, {1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace chicane::experiments
