// Minimum-curvature raceline: the curvature gradient against finite differences, the analytic
// optimum on a circular track, IMS: inside the bounds, less curvature than the centre line, and
// every solve holding the process-wide Ipopt lock.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <cstdio>
#include <random>
#include <thread>

#include "common/ipopt_lock.h"
#include "planning/geometry.h"
#include "models/vehicle_params.h"
#include "planning/min_curvature.h"
#include "planning/raceline.h"
#include "planning/track.h"

namespace chicane::planning {
namespace {

const std::string kData = std::string(CHICANE_SOURCE_DIR) + "/data/tracks/";

TEST(MinCurvatureTest, CurvatureGradientMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Vec2 p[3] = {Vec2(-3.0 + 0.3 * u(rng), 0.5 * u(rng)), Vec2(0.3 * u(rng), 0.5 * u(rng)),
                 Vec2(3.0 + 0.3 * u(rng), 0.5 * u(rng))};
    Vec2 nrm[3];
    for (auto& v : nrm) v = Vec2(u(rng), 1.0).normalized();
    double k = 0.0, g[3];
    CurvatureGradient(p[0], p[1], p[2], nrm[0], nrm[1], nrm[2], &k, g);
    const Polyline line = {p[0], p[1], p[2]};
    EXPECT_NEAR(k, DiscreteCurvature(line, false)[1], 1e-14);
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-6;
      Vec2 q[3] = {p[0], p[1], p[2]};
      q[j] += h * nrm[j];
      double kp = 0.0, kmn = 0.0, dummy[3];
      CurvatureGradient(q[0], q[1], q[2], nrm[0], nrm[1], nrm[2], &kp, dummy);
      q[j] -= 2.0 * h * nrm[j];
      CurvatureGradient(q[0], q[1], q[2], nrm[0], nrm[1], nrm[2], &kmn, dummy);
      EXPECT_NEAR(g[j], (kp - kmn) / (2.0 * h), 1e-6 * (1.0 + std::abs(g[j])));
    }
  }
}

/// A closed circular track of radius r with width w on both sides, counter-clockwise.
Track CircleTrack(double r, double w, int n) {
  Track t;
  t.source = "circle";
  t.closed = true;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    TrackPoint p;
    p.x_m = r * std::cos(a);
    p.y_m = r * std::sin(a);
    p.w_left_m = w;
    p.w_right_m = w;
    t.points.push_back(p);
    t.left_bound.emplace_back((r - w) * std::cos(a), (r - w) * std::sin(a));
    t.right_bound.emplace_back((r + w) * std::cos(a), (r + w) * std::sin(a));
  }
  return t;
}

TEST(MinCurvatureTest, CircleGoesToTheOutsideBound) {
  // On a circle the least curvature is the largest circle allowed: radius r + w - keep.
  const double r = 100.0, w = 6.0;
  MinCurvatureOptions o;
  o.smoothing_sigma_m = 0.0;
  const MinCurvatureResult res = OptimizeMinCurvature(CircleTrack(r, w, 400), o);
  ASSERT_EQ(res.status, MinCurvatureResult::Status::kConverged) << res.BriefReport();
  const double keep = 0.5 * o.vehicle_width_m + o.safety_margin_m;
  for (double a : res.alpha_m) EXPECT_NEAR(a, -(w - keep), 5e-3);  // widths measured to 400-gon chords
  for (const Vec2& p : res.path) EXPECT_NEAR(p.norm(), r + w - keep, 0.02);
  // The discrete curvature of the resampled chords carries millimetre radial noise through the second
  // difference (about 0.1 m at 3 m steps): 1 % on the maximum.
  EXPECT_NEAR(res.kappa_max_raceline_radpm, 1.0 / (r + w - keep), 0.01 / (r + w - keep));
}

TEST(MinCurvatureTest, SolvesHoldTheProcessWideIpoptLock) {
  // MUMPS is not thread-safe, so the raceline's QPs take common::IpoptMutex() like the MPC's NLPs:
  // while this thread holds it, the solve in the other thread cannot finish (unlocked it takes
  // ~0.3 s, so a missing lock shows here); once released, it does.
  std::unique_lock<std::mutex> held(common::IpoptMutex());
  std::atomic<bool> done{false};
  MinCurvatureResult res;
  std::thread solver([&] {
    MinCurvatureOptions o;
    o.smoothing_sigma_m = 0.0;
    res = OptimizeMinCurvature(CircleTrack(100.0, 6.0, 400), o);
    done = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_FALSE(done.load());
  held.unlock();
  solver.join();
  EXPECT_TRUE(done.load());
  EXPECT_EQ(res.status, MinCurvatureResult::Status::kConverged) << res.BriefReport();
}

TEST(MinCurvatureTest, ImsRacelineStaysInsideAndCurvesLess) {
  // The whole generator as `chicane raceline` runs it with its defaults (one Ipopt run serves
  // the geometry checks and the shipped-file check).
  const Track track = LoadCentreLineCsv(kData + "IMS.csv");
  const auto params = models::LoadVehicleParams(models::DefaultVehicleFile());
  RacelineGenerationOptions g;
  g.geometry.vehicle_width_m = params.width_m;
  g.turn_bank_rad = kImsTurnBankRad;
  const RacelineGenerationResult gen = GenerateRaceline(track, params, g);
  ASSERT_TRUE(gen.ok());
  const MinCurvatureOptions& o = g.geometry;
  const MinCurvatureResult& res = gen.geometry;
  ASSERT_NE(res.status, MinCurvatureResult::Status::kFailed) << res.BriefReport();
  EXPECT_EQ(res.status, MinCurvatureResult::Status::kConverged) << res.BriefReport();
  // Curvature: lower maximum than the raw and the smoothed centre line, and lower total.
  EXPECT_LT(res.kappa_max_raceline_radpm, res.kappa_max_centre_radpm);
  EXPECT_LT(res.kappa_max_raceline_radpm, res.kappa_max_reference_radpm);
  EXPECT_LT(res.curvature_cost_raceline, 0.9 * res.curvature_cost_reference);
  std::printf("%s\n", res.BriefReport().c_str());
  // Inside: every point lies within the outer (right) boundary polygon and outside the inner
  // (left) one, at least half the car plus the margin from both, up to the linearisation of the
  // boundary between its 5 m vertices (1 cm).
  const double keep = 0.5 * o.vehicle_width_m + o.safety_margin_m;
  double min_dist = 1e9;
  for (const Vec2& p : res.path) {
    EXPECT_TRUE(PointInPolygon(p, track.right_bound));
    EXPECT_FALSE(PointInPolygon(p, track.left_bound));
    min_dist = std::min({min_dist, DistanceToPolyline(p, track.left_bound, true),
                         DistanceToPolyline(p, track.right_bound, true)});
  }
  EXPECT_GT(min_dist, keep - 0.01);
  // The optimum uses the track: somewhere it runs near each boundary.
  double lo = 0.0, hi = 0.0;
  for (double a : res.alpha_m) {
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  EXPECT_GT(hi, 4.0);
  EXPECT_LT(lo, -4.0);
  EXPECT_NEAR(gen.min_distance_to_bounds_m, min_dist, 1e-9);

  // data/racelines/ims_raceline.csv is this result; a change of the planner or the vehicle file
  // that moves it must regenerate the file (see data/PROVENANCE.md).
  const Raceline shipped = LoadRacelineCsv(DefaultRacelineFile());
  ASSERT_EQ(shipped.points.size(), gen.raceline.points.size());
  for (std::size_t i = 0; i < shipped.points.size(); ++i) {
    EXPECT_NEAR(shipped.points[i].x_m, gen.raceline.points[i].x_m, 1e-3);
    EXPECT_NEAR(shipped.points[i].y_m, gen.raceline.points[i].y_m, 1e-3);
    EXPECT_NEAR(shipped.points[i].v_ref_mps, gen.raceline.points[i].v_ref_mps, 1e-3);
    EXPECT_NEAR(shipped.points[i].bank_rad, gen.raceline.points[i].bank_rad, 1e-5);
  }
}

}  // namespace
}  // namespace chicane::planning
