// Conditioning and fits against analytic truths: the Butterworth magnitude, zero phase, a known
// delay, white-noise level, the errors-in-variables attenuation factor, Pacejka parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "identification/conditioning.h"
#include "identification/fits.h"
#include "models/tyre.h"

namespace chicane::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Conditioning, ZeroPhaseLowPassHasTheSquaredButterworthGainAndNoLag) {
  const double fs = 100.0, fc = 5.0;
  for (double f : {1.0, 3.0, 5.0, 8.0}) {
    std::vector<double> x(4000);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2.0 * kPi * f * static_cast<double>(i) / fs);
    const std::vector<double> y = ZeroPhaseLowPass(x, fc, fs);
    // Bilinear-transformed 2nd-order Butterworth, run twice: |H|^2 = 1 / (1 + (tan(pi f/fs)/tan(pi fc/fs))^4).
    const double w = std::tan(kPi * f / fs) / std::tan(kPi * fc / fs);
    const double gain = 1.0 / (1.0 + std::pow(w, 4));
    double worst = 0.0;
    for (std::size_t i = 1000; i < 3000; ++i) worst = std::max(worst, std::abs(y[i] - gain * x[i]));
    EXPECT_LT(worst, 1e-3) << f << " Hz";  // in phase with the input: zero lag
  }
}

TEST(Conditioning, DifferentiateMatchesTheAnalyticDerivative) {
  const double dt = 0.01;
  std::vector<double> x(500);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(1.3 * dt * static_cast<double>(i));
  const std::vector<double> d = Differentiate(x, dt);
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    EXPECT_NEAR(d[i], 1.3 * std::cos(1.3 * dt * static_cast<double>(i)), 1.3 * 1.3 * 1.3 * dt * dt);
  }
}

TEST(Conditioning, CrossCorrelationFindsAKnownSubSampleDelay) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> x(6000);
  for (double& v : x) v = n(rng);
  x = ZeroPhaseLowPass(x, 3.0, 100.0);  // a smooth, broadband excitation
  const double delay = 0.0437;
  std::vector<double> y = DelaySignal(x, delay, 0.01);
  std::vector<std::vector<std::uint8_t>> valid{std::vector<std::uint8_t>(x.size(), 1)};
  double rho = 0.0;
  const double found = EstimateDelay({x}, {y}, valid, 0.01, 0.2, &rho);
  EXPECT_NEAR(found, delay, 1e-3);
  EXPECT_GT(rho, 0.99);
  // Masked stretches (zeroed in both) must not pull the estimate to zero.
  for (std::size_t i = 2000; i < 2600; ++i) {
    x[i] = y[i] = 0.0;
    valid[0][i] = 0;
  }
  EXPECT_NEAR(EstimateDelay({x}, {y}, valid, 0.01, 0.2, &rho), delay, 1e-3);
}

TEST(Conditioning, NoiseLevelIsRecoveredFromWhatTheFilterRemoved) {
  LogData log;
  log.source = "synthetic";
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::size_t N = 20000;
  log.segment_start = {0};
  for (std::size_t i = 0; i < N; ++i) {
    const double t = 0.01 * static_cast<double>(i);
    log.t_s.push_back(t);
    log.vx_mps.push_back(30.0);
    log.vy_mps.push_back(0.2 * std::sin(0.5 * t) + 0.05 * n(rng));
    log.yaw_rate_radps.push_back(0.1 * std::sin(0.7 * t) + 0.005 * n(rng));
    log.ay_mps2.push_back(3.0 * std::sin(0.7 * t) + 0.2 * n(rng));
    log.steer_rad.push_back(0.01 * std::sin(0.7 * t) + 1e-3 * n(rng));
    log.bank_rad.push_back(0.0);
  }
  ConditioningOptions o;
  const ConditionedLog c = ConditionLog(log, o);
  EXPECT_DOUBLE_EQ(c.sample_rate_hz, 100.0);
  EXPECT_NEAR(c.noise.raw_vy_mps, 0.05, 0.05 * 0.05);
  EXPECT_NEAR(c.noise.raw_yaw_rate_radps, 0.005, 0.005 * 0.05);
  EXPECT_NEAR(c.noise.raw_ay_mps2, 0.2, 0.2 * 0.05);
  EXPECT_NEAR(c.noise.raw_steer_rad, 1e-3, 1e-3 * 0.05);
  // The filtered level agrees with the standard deviation of filtered pure noise.
  std::vector<double> w(N);
  for (double& v : w) v = n(rng);
  const std::vector<double> wf = ZeroPhaseLowPass(w, o.cutoff_hz, 100.0);
  double s = 0.0;
  for (std::size_t i = 1000; i + 1000 < N; ++i) s += wf[i] * wf[i];
  const double sd = std::sqrt(s / static_cast<double>(N - 2000));
  EXPECT_NEAR(c.noise.vy_mps / c.noise.raw_vy_mps, sd, 0.03 * sd);
}

struct EivData {
  std::vector<double> t, a, f, var, load, sel;
  std::vector<std::uint8_t> mask;
};
/// F = c1 alpha + c3 alpha^3 + force noise, alpha uniform on +-0.01 measured with noise sigma.
EivData MakeEivData(double c1, double c3, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::size_t N = 200000;
  EivData d;
  d.var.assign(N, sigma * sigma);
  d.load.assign(N, 3500.0);
  d.mask.assign(N, 1);
  for (std::size_t i = 0; i < N; ++i) {
    const double at = u(rng);
    d.t.push_back(0.01 * static_cast<double>(i));
    d.a.push_back(at + sigma * n(rng));
    d.f.push_back(c1 * at + c3 * at * at * at + 20.0 * n(rng));
    d.sel.push_back(at);  // select on a quantity without alpha's noise (the fit's rule)
  }
  return d;
}

TEST(Fits, AdjustedLeastSquaresRemovesTheErrorsInVariablesAttenuation) {
  const double c1 = 250000.0, sigma = 0.002;
  LinearFitOptions o;
  o.max_slip_rad = 0.02;
  o.bootstrap_samples = 200;
  o.min_slip_to_noise = 2.0;  // slip std 0.0058 rad against noise 0.002 rad: a hard case on purpose
  {
    // Straight line: OLS is attenuated by exactly var / (var + sigma^2) (var = 0.01^2 / 3).
    const EivData d = MakeEivData(c1, 0.0, sigma, 11);
    o.cubic_term = false;
    const LinearFitResult r = FitLinearStiffness(d.t, d.a, d.f, d.var, d.load, d.mask, d.sel, o);
    ASSERT_TRUE(r.ok) << r.message;
    const double var = 0.01 * 0.01 / 3.0;
    EXPECT_NEAR(r.ols_stiffness_N_per_rad / c1, var / (var + sigma * sigma), 0.005);
    EXPECT_NEAR(r.direct_stiffness_N_per_rad / c1, 1.0, 0.01);
    EXPECT_NEAR(r.stiffness_N_per_rad / c1, 1.0, 0.01);
    EXPECT_LE(r.ci95_low, c1);
    EXPECT_GE(r.ci95_high, c1);
    EXPECT_NEAR(r.per_load_per_rad * 3500.0 / c1, 1.0, 0.01);
    EXPECT_NEAR(r.load_N, 3500.0, 1e-9);
  }
  {
    // With curvature and the cubic term.
    const EivData d = MakeEivData(c1, -4e8, sigma, 12);
    o.cubic_term = true;
    const LinearFitResult r = FitLinearStiffness(d.t, d.a, d.f, d.var, d.load, d.mask, d.sel, o);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_NEAR(r.stiffness_N_per_rad / c1, 1.0, 0.01);
    EXPECT_NEAR(r.cubic_N_per_rad3 / -4e8, 1.0, 0.1);
    EXPECT_LE(r.ci95_low, c1);
    EXPECT_GE(r.ci95_high, c1);
  }
}

TEST(Fits, TooLittleExcitationIsRefused) {
  std::vector<double> t(1000), a(1000, 0.0), f(1000, 0.0), var(1000, 1e-6), load(1000, 3500.0);
  std::vector<std::uint8_t> mask(1000, 1);
  for (std::size_t i = 0; i < 1000; ++i) t[i] = 0.01 * static_cast<double>(i);
  LinearFitOptions o;
  const LinearFitResult r = FitLinearStiffness(t, a, f, var, load, mask, a, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("too little excitation"), std::string::npos);
}

TEST(Fits, PacejkaParametersComeBackFromDataBeyondThePeak) {
  const double B = 12.0, C = 1.9, D = 1.5, E = 0.3;
  std::vector<double> a, y;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double al = -0.25 + 0.5 * i / 19999.0;
    a.push_back(al);
    y.push_back(D * models::PacejkaShape(B, C, E, al) + 0.005 * n(rng));
  }
  std::vector<std::uint8_t> mask(a.size(), 1);
  PacejkaFitOptions o;
  const PacejkaFitResult r = FitPacejka(a, y, mask, {20.0, 2.0, 1.0, 0.0}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(r.params[0], B, 0.02 * B);
  EXPECT_NEAR(r.params[1], C, 0.02 * C);
  EXPECT_NEAR(r.params[2], D, 0.01 * D);
  EXPECT_NEAR(r.params[3], E, 0.05);
  EXPECT_TRUE(r.identifiable) << r.message;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_LE(r.ci95_low[k], r.params[k]);
    EXPECT_GE(r.ci95_high[k], r.params[k]);
  }
}

TEST(Fits, PacejkaFromTheLinearRangeOnlyIsFlaggedNotIdentifiable) {
  const double B = 22.0, C = 2.2, D = 1.6, E = 1.0;
  std::vector<double> a, y;
  for (int i = 0; i < 5000; ++i) {
    const double al = -0.008 + 0.016 * i / 4999.0;
    a.push_back(al);
    y.push_back(D * models::PacejkaShape(B, C, E, al));
  }
  std::vector<std::uint8_t> mask(a.size(), 1);
  const PacejkaFitResult r = FitPacejka(a, y, mask, {B, C, D, E}, PacejkaFitOptions{});
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.identifiable);
  EXPECT_FALSE(r.warnings.empty());
  // The slope at the origin is still right: B C D.
  EXPECT_NEAR(r.params[0] * r.params[1] * r.params[2], B * C * D, 0.01 * B * C * D);
}

}  // namespace
}  // namespace chicane::identification
