// Speed profile: never asks for more than the friction, power and brake limits it was given
// (checked with bounds computed here from the model functions and the analytic drag), honours
// the cap, and its lap time follows the limit fraction; the IMS turns are lateral-limited.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "models/powertrain.h"
#include "models/single_track.h"
#include "models/tyre.h"
#include "models/vehicle_params.h"
#include "planning/raceline.h"
#include "planning/speed_profile.h"
#include "planning/track.h"

namespace chicane::planning {
namespace {

class SpeedProfileTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    params_ = new models::VehicleParams(models::LoadVehicleParams(models::DefaultVehicleFile()));
    // The shipped IMS raceline's geometry and bank (min_curvature_test checks it is what the
    // generator produces); s, kappa and psi are recomputed from its points on loading.
    line_ = new Raceline(LoadRacelineCsv(DefaultRacelineFile()));
  }
  static void TearDownTestSuite() {
    delete params_;
    delete line_;
  }
  static SpeedProfileResult Profile(const SpeedProfileOptions& o) {
    std::vector<double> s, k, b;
    for (const RacelinePoint& q : line_->points) {
      s.push_back(q.s_m);
      k.push_back(q.kappa_radpm);
      b.push_back(q.bank_rad);
    }
    return ComputeSpeedProfile(SpeedLimits(*params_, o), s, k, b, true, line_->length_m - s.back());
  }
  static models::VehicleParams* params_;
  static Raceline* line_;
};
models::VehicleParams* SpeedProfileTest::params_ = nullptr;
Raceline* SpeedProfileTest::line_ = nullptr;

TEST_F(SpeedProfileTest, NeverExceedsTheLimitsItWasGiven) {
  const models::VehicleParams& p = *params_;
  for (double frac : {0.6, 0.9}) {
    SpeedProfileOptions o;
    o.limit_fraction = frac;
    o.brake_pressure_limit_kPa = 1800.0;  // the paper's controller limit, below the friction limit
    const SpeedProfileResult r = Profile(o);
    ASSERT_EQ(r.status, SpeedProfileResult::Status::kOk);
    const std::size_t n = r.v_mps.size();
    const double m = p.mass_kg, g = p.gravity_mps2;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + 1) % n;
      const double v = r.v_mps[i];
      const RacelinePoint& q = line_->points[i];
      // Lateral: the tyres' total peak force at this speed bounds m (v^2 kappa - g sin bank).
      double fzf = 0.0, fzr = 0.0;
      models::ComputeNormalLoads(p, v, 0.0, q.bank_rad, &fzf, &fzr);
      const double fy_max = frac * (models::PacejkaPeakFactor(p.tyre_front, 0.5 * fzf) * fzf +
                                    models::PacejkaPeakFactor(p.tyre_rear, 0.5 * fzr) * fzr);
      EXPECT_LE(std::abs(m * (v * v * q.kappa_radpm - g * std::sin(q.bank_rad))), fy_max * (1.0 + 1e-9)) << i;
      // Longitudinal on segment i -> j: bounds over the speeds the segment spans.
      const double a = r.ax_mps2[i];
      const double v0 = std::min(v, r.v_mps[j]), v1 = std::max(v, r.v_mps[j]);
      double a_up = -1e9, d_up = -1e9;
      for (int k = 0; k <= 4; ++k) {
        const double vs = v0 + (v1 - v0) * k / 4.0;
        const double drag = 0.5 * p.air_density_kg_per_m3 * p.drag_area_m2 * vs * vs;  // analytic
        double best = 0.0;
        for (int gear = 1; gear <= p.num_gears(); ++gear) {
          best = std::max(best, models::ComputePowertrain(p, vs, 100.0, gear, false).wheel_force_N);
        }
        a_up = std::max(a_up, (frac * best - drag) / m);
        models::ComputeNormalLoads(p, vs, 0.0, q.bank_rad, &fzf, &fzr);
        const double roll_max = p.rolling_resistance_coeff * (fzf + fzr) * 1.001;
        const double brake = frac * 1800.0 *
                             (p.brake_torque_gain_front_Nm_per_kPa / p.tyre_front.radius_m +
                              p.brake_torque_gain_rear_Nm_per_kPa / p.tyre_rear.radius_m);
        const double friction = frac * (p.tyre_front.longitudinal_friction_coeff * fzf +
                                        p.tyre_rear.longitudinal_friction_coeff * fzr);
        d_up = std::max(d_up, (std::min(brake, friction) + drag + roll_max) / m);
      }
      EXPECT_LE(a, a_up + 1e-6) << "segment " << i << " frac " << frac;
      EXPECT_LE(-a, d_up + 1e-6) << "segment " << i << " frac " << frac;
    }
  }
}

TEST_F(SpeedProfileTest, CapIsHonouredAndFractionOrdersLapTimes) {
  SpeedProfileOptions slow, fast, capped;
  slow.limit_fraction = 0.6;
  fast.limit_fraction = 0.95;
  capped.v_max_mps = 50.0;
  const SpeedProfileResult a = Profile(slow), b = Profile(fast), c = Profile(capped);
  EXPECT_GT(a.lap_time_s, b.lap_time_s);
  for (double v : c.v_mps) EXPECT_LE(v, 50.0);
  // At a constant 50 m/s the lap takes length / 50 (the cap binds everywhere on IMS).
  EXPECT_NEAR(c.lap_time_s, line_->length_m / 50.0, 1e-6);
}

TEST_F(SpeedProfileTest, ImsTurnsAreLateralLimited) {
  SpeedProfileOptions o;
  const SpeedProfileResult r = Profile(o);
  // The slowest point is in a turn at its cornering limit, and that limit is the analytic one:
  // with ax = 0 the rear axle binds when m v^2 kappa - m g sin b = frac D_r Fz_r(v) L / lf.
  const auto it = std::min_element(r.v_mps.begin(), r.v_mps.end());
  const std::size_t i = static_cast<std::size_t>(it - r.v_mps.begin());
  EXPECT_GT(std::abs(line_->points[i].kappa_radpm), 0.003);
  EXPECT_NEAR(r.v_mps[i], r.v_corner_mps[i], 0.05);
  const models::VehicleParams& p = *params_;
  const double v = r.v_corner_mps[i], k = line_->points[i].kappa_radpm, b = line_->points[i].bank_rad;
  double fzf = 0.0, fzr = 0.0;
  models::ComputeNormalLoads(p, v, 0.0, b, &fzf, &fzr);
  const double L = p.wheelbase_m();
  const double use_f = p.mass_kg * (v * v * k - p.gravity_mps2 * std::sin(b)) * p.cg_to_rear_axle_m / L /
                       (o.limit_fraction * models::PacejkaPeakFactor(p.tyre_front, 0.5 * fzf) * fzf);
  const double use_r = p.mass_kg * (v * v * k - p.gravity_mps2 * std::sin(b)) * p.cg_to_front_axle_m / L /
                       (o.limit_fraction * models::PacejkaPeakFactor(p.tyre_rear, 0.5 * fzr) * fzr);
  EXPECT_NEAR(std::max(use_f, use_r), 1.0, 1e-4);
  // Bank helps: the same turn flat is slower.
  const SpeedLimits lim(p, o);
  EXPECT_LT(lim.MaxCorneringSpeed(k, 0.0), lim.MaxCorneringSpeed(k, b));
}

TEST_F(SpeedProfileTest, TopSpeedIsWhereDriveMeetsResistance) {
  // On a long straight (open line) the profile approaches the speed where the drive force of the
  // best gear equals drag plus rolling resistance: found here by bisection on the model.
  std::vector<double> s, k, b;
  for (int i = 0; i < 4000; ++i) {
    s.push_back(5.0 * i);
    k.push_back(0.0);
    b.push_back(0.0);
  }
  SpeedProfileOptions o;
  o.limit_fraction = 1.0;
  const SpeedLimits lim(*params_, o);
  const SpeedProfileResult r = ComputeSpeedProfile(lim, s, k, b, false, 0.0);
  double lo = 30.0, hi = 120.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (models::MaxDriveForce(*params_, mid, 100.0) > lim.Resistance(mid, 0.0) ? lo : hi) = mid;
  }
  EXPECT_NEAR(r.v_mps[3000], lo, 0.05);
}

}  // namespace
}  // namespace chicane::planning

