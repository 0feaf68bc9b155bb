// Online planner: Newton projection against brute force (also across the start/finish wrap and
// after a jump), the local path's shape, speed caps and ramps for flags, remote maximum, stop
// request and timeouts, the raceline-switch blend, and no allocation in the cycle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/vehicle_params.h"
#include "planning/online_planner.h"
#include "planning/raceline.h"
#include "tests/common/alloc_counter.h"

namespace chicane::planning {
namespace {

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    params_ = new models::VehicleParams(models::LoadVehicleParams(models::DefaultVehicleFile()));
    line_ = new Raceline(LoadRacelineCsv(DefaultRacelineFile()));
  }
  static void TearDownTestSuite() {
    delete params_;
    delete line_;
  }
  static models::VehicleParams* params_;
  static Raceline* line_;

  /// Brute force: the whole spline sampled every 0.25 m, then every 5 mm within 1 m of the best
  /// sample (IMS's other branches are over 100 m away), then ternary search.
  static double BruteForceDistance(const ClosedQuinticSpline& sp, double x, double y, double* u_best) {
    int seg = -1;
    double best = 1e18, bu = 0.0;
    auto scan = [&](double from, double to, double step) {
      for (double u = from; u < to; u += step) {
        const SplineSample s = sp.Evaluate(u, &seg);
        const double d = std::hypot(s.x_m - x, s.y_m - y);
        if (d < best) {
          best = d;
          bu = u;
        }
      }
    };
    scan(0.0, sp.length(), 0.25);
    scan(bu - 1.0, bu + 1.0, 0.005);
    double lo = bu - 0.005, hi = bu + 0.005;
    for (int it = 0; it < 100; ++it) {
      const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
      const SplineSample a = sp.Evaluate(m1, &seg), b = sp.Evaluate(m2, &seg);
      if (std::hypot(a.x_m - x, a.y_m - y) < std::hypot(b.x_m - x, b.y_m - y)) hi = m2;
      else lo = m1;
    }
    *u_best = sp.Wrap(0.5 * (lo + hi));
    const SplineSample s = sp.Evaluate(*u_best, &seg);
    return std::hypot(s.x_m - x, s.y_m - y);
  }

  static double CircularGap(double a, double b, double period) {
    const double d = std::fmod(std::abs(a - b), period);
    return std::min(d, period - d);
  }

  PlannerInput InputAt(double u, double lateral_m, double now_s, double v_mps, const OnlinePlanner& planner) const {
    int seg = -1;
    const SplineSample s = planner.spline(0).Evaluate(u, &seg);
    PlannerInput in;
    in.now_s = now_s;
    in.pose.t_s = now_s;
    in.pose.valid = true;
    in.pose.x_m = s.x_m - std::sin(s.psi_rad) * lateral_m;
    in.pose.y_m = s.y_m + std::cos(s.psi_rad) * lateral_m;
    in.pose.psi_rad = s.psi_rad;
    in.pose.v_mps = v_mps;
    in.race_control.t_s = now_s;
    return in;
  }
};
models::VehicleParams* PlannerTest::params_ = nullptr;
Raceline* PlannerTest::line_ = nullptr;

TEST_F(PlannerTest, NewtonMatchesBruteForceFromANearbyStart) {
  const OnlinePlanner planner({*line_}, *params_);
  const ClosedQuinticSpline& sp = planner.spline(0);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> along(0.0, sp.length()), lateral(-8.0, 8.0), offset(-5.0, 5.0);
  for (int trial = 0; trial < 12; ++trial) {
    const double u_true = along(rng);
    int seg = -1;
    const SplineSample s = sp.Evaluate(u_true, &seg);
    const double n = lateral(rng);
    const double x = s.x_m - std::sin(s.psi_rad) * n, y = s.y_m + std::cos(s.psi_rad) * n;
    double u = 0.0;
    ASSERT_TRUE(planner.NewtonProject(0, x, y, u_true + offset(rng), &u));
    double ub = 0.0;
    const double d_brute = BruteForceDistance(sp, x, y, &ub);
    const SplineSample p = sp.Evaluate(u, &seg);
    EXPECT_NEAR(std::hypot(p.x_m - x, p.y_m - y), d_brute, 1e-6);
    EXPECT_LT(CircularGap(u, ub, sp.length()), 1e-3);
    EXPECT_NEAR(std::abs(n), d_brute, 1e-3);  // the offset was along the normal
  }
}

TEST_F(PlannerTest, NewtonAcrossTheStartFinishWrap) {
  const OnlinePlanner planner({*line_}, *params_);
  const ClosedQuinticSpline& sp = planner.spline(0);
  int seg = -1;
  // Car 1.5 m past the start line, previous solution 2 m before it (u near the period).
  const SplineSample s = sp.Evaluate(1.5, &seg);
  const double x = s.x_m + 0.7 * -std::sin(s.psi_rad), y = s.y_m + 0.7 * std::cos(s.psi_rad);
  double u = 0.0;
  ASSERT_TRUE(planner.NewtonProject(0, x, y, sp.length() - 2.0, &u));
  double ub = 0.0;
  BruteForceDistance(sp, x, y, &ub);
  EXPECT_LT(CircularGap(u, ub, sp.length()), 1e-3);
  EXPECT_NEAR(u, 1.5, 1e-3);
  // And the other way round.
  const SplineSample b = sp.Evaluate(sp.length() - 1.0, &seg);
  ASSERT_TRUE(planner.NewtonProject(0, b.x_m, b.y_m, 2.0, &u));
  EXPECT_NEAR(u, sp.length() - 1.0, 1e-3);
}

TEST_F(PlannerTest, JumpFallsBackToTheGlobalSearch) {
  OnlinePlanner planner({*line_}, *params_);
  const ClosedQuinticSpline& sp = planner.spline(0);
  LocalPath path;
  EXPECT_EQ(planner.Step(InputAt(100.0, 0.0, 0.0, 80.0, planner), &path), PathStatus::kRecovered);  // first call
  EXPECT_EQ(planner.Step(InputAt(101.6, 0.0, 0.02, 80.0, planner), &path), PathStatus::kOk);
  EXPECT_NEAR(path.s_m, 101.6, 1e-3);
  // The car reappears 2 km further on (e.g. localization reset): Newton from 101.6 would not get
  // there; the global search does.
  PlannerInput in = InputAt(2100.0, 2.0, 0.04, 80.0, planner);
  EXPECT_EQ(planner.Step(in, &path), PathStatus::kRecovered);
  double ub = 0.0;
  BruteForceDistance(sp, in.pose.x_m, in.pose.y_m, &ub);
  EXPECT_LT(CircularGap(path.s_m, ub, sp.length()), 1e-3);
  EXPECT_NEAR(path.cross_track_error_m, 2.0, 1e-3);
  EXPECT_EQ(planner.Step(InputAt(2101.6, 2.0, 0.06, 80.0, planner), &path), PathStatus::kOk);
}

TEST_F(PlannerTest, LocalPathIsInTheVehicleFrameAndSpacedBySpeed) {
  OnlinePlanner planner({*line_}, *params_);
  LocalPath path;
  PlannerInput in = InputAt(500.0, 1.0, 10.0, 70.0, planner);
  in.pose.psi_rad += 0.05;  // car yawed 0.05 rad to the left of the line
  planner.Step(in, &path);
  ASSERT_EQ(path.size, 51);
  EXPECT_NEAR(path.cross_track_error_m, 1.0, 1e-6);
  EXPECT_NEAR(path.heading_error_rad, 0.05, 1e-9);
  // First point: on the line 1 m to the right of the car's position, seen from a car yawed 0.05 rad
  // to the left: (-sin 0.05, -cos 0.05) in B.
  EXPECT_NEAR(path.points[0].x_m, -std::sin(0.05), 1e-6);
  EXPECT_NEAR(path.points[0].y_m, -std::cos(0.05), 1e-6);
  EXPECT_NEAR(path.points[0].psi_rad, -0.05, 1e-9);
  // Spacing: the speed over one step (3 m knots, chord parameter: 0.2 % tolerance).
  double length = 0.0;
  for (int k = 1; k < path.size; ++k) {
    const PathPoint& a = path.points[static_cast<std::size_t>(k - 1)];
    const PathPoint& b = path.points[static_cast<std::size_t>(k)];
    const double d = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    EXPECT_NEAR(d, a.v_ref_mps * 0.05, 2e-3 * a.v_ref_mps * 0.05 + 1e-6);
    EXPECT_NEAR(b.t_s - a.t_s, 0.05, 1e-12);
    length += d;
  }
  EXPECT_GT(length, 2.5 * 70.0);
  // World and vehicle coordinates agree through the pose.
  const PathPoint& q = path.points[20];
  const double c = std::cos(in.pose.psi_rad), s = std::sin(in.pose.psi_rad);
  EXPECT_NEAR(in.pose.x_m + c * q.x_m - s * q.y_m, q.x_world_m, 1e-9);
  EXPECT_NEAR(in.pose.y_m + s * q.x_m + c * q.y_m, q.y_world_m, 1e-9);
  // v_ref at the car is the raceline's profile there.
  int seg = -1;
  EXPECT_NEAR(path.points[0].v_ref_mps, planner.spline(0).Evaluate(500.0, &seg).v_ref_mps, 1e-9);
}

TEST_F(PlannerTest, RedFlagStopsAlongTheLineWithARamp) {
  OnlinePlannerOptions o;
  OnlinePlanner planner({*line_}, *params_, o);
  LocalPath path;
  double u = 200.0, v = 80.0, prev_v = -1.0;
  bool stopped = false;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.02 * k;
    PlannerInput in = InputAt(u, 0.0, t, v, planner);
    if (t >= 1.0) in.race_control.flag = TrackFlag::kRed;
    const PathStatus st = planner.Step(in, &path);
    const double v_ref = path.points[0].v_ref_mps;
    if (t >= 1.0) {
      EXPECT_EQ(st, PathStatus::kStopping);
      // No step: each cycle lowers the reference by at most the stop deceleration.
      EXPECT_LE(prev_v - v_ref, o.stop_decel_mps2 * 0.02 + 1e-9);
      // Along the path the ramp continues at the same rate.
      for (int i = 1; i < path.size; ++i) {
        EXPECT_LE(path.points[static_cast<std::size_t>(i - 1)].v_ref_mps - path.points[static_cast<std::size_t>(i)].v_ref_mps,
                  o.stop_decel_mps2 * o.step_s + 1e-9);
      }
    }
    if (v_ref == 0.0) stopped = true;
    // Never shorter than the controllers' lookahead, also at standstill.
    double length = 0.0;
    for (int i = 1; i < path.size; ++i) {
      length += std::hypot(path.points[static_cast<std::size_t>(i)].x_m - path.points[static_cast<std::size_t>(i - 1)].x_m,
                           path.points[static_cast<std::size_t>(i)].y_m - path.points[static_cast<std::size_t>(i - 1)].y_m);
    }
    EXPECT_GE(length, o.min_length_m * 0.995);
    prev_v = v_ref;
    v = v_ref;  // a car that follows its reference exactly
    u += v * 0.02;
  }
  EXPECT_TRUE(stopped);
  // From about 80 m/s at 8 m/s^2: 10 s, i.e. at t = 11 s.
  EXPECT_EQ(path.points[0].v_ref_mps, 0.0);
  EXPECT_EQ(path.points[static_cast<std::size_t>(path.size - 1)].v_ref_mps, 0.0);
}

TEST_F(PlannerTest, YellowFlagCapsAt80MphAfterARamp) {
  OnlinePlannerOptions o;
  OnlinePlanner planner({*line_}, *params_, o);
  LocalPath path;
  double u = 200.0, prev = -1.0;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.02 * k;
    PlannerInput in = InputAt(u, 0.0, t, 80.0, planner);
    if (t >= 1.0) in.race_control.flag = TrackFlag::kYellow;
    EXPECT_NE(planner.Step(in, &path), PathStatus::kStopping);
    const double v = path.points[0].v_ref_mps;
    if (prev >= 0.0) {
      EXPECT_LE(prev - v, o.decel_mps2 * 0.02 + 1e-9);
    }
    prev = v;
    u += v * 0.02;
  }
  // 80 m/s down to 35.76 m/s at 6 m/s^2 takes 7.4 s; at 12 s every point is capped.
  for (int i = 0; i < path.size; ++i) EXPECT_NEAR(path.points[static_cast<std::size_t>(i)].v_ref_mps, 80.0 * 0.44704, 1e-9);
  // Back to green: the cap rises again at accel_mps2, no step.
  for (int k = 600; k < 650; ++k) {
    planner.Step(InputAt(u, 0.0, 0.02 * k, 35.0, planner), &path);
    const double v = path.points[0].v_ref_mps;
    EXPECT_LE(v - prev, o.accel_mps2 * 0.02 + 1e-9);
    EXPECT_GE(v, prev - 1e-9);
    prev = v;
  }
  EXPECT_GT(prev, 80.0 * 0.44704 + 0.5 * o.accel_mps2 * 0.9);
}

TEST_F(PlannerTest, RemoteMaximumAndStopRequest) {
  OnlinePlanner planner({*line_}, *params_);
  LocalPath path;
  double u = 300.0;
  for (int k = 0; k < 500; ++k) {
    PlannerInput in = InputAt(u, 0.0, 0.02 * k, 80.0, planner);
    in.race_control.v_max_mps = 50.0;
    planner.Step(in, &path);
    u += path.points[0].v_ref_mps * 0.02;
  }
  for (int i = 0; i < path.size; ++i) EXPECT_LE(path.points[static_cast<std::size_t>(i)].v_ref_mps, 50.0 + 1e-9);
  EXPECT_NEAR(path.points[0].v_ref_mps, 50.0, 1e-9);
  for (int k = 500; k < 1000; ++k) {
    PlannerInput in = InputAt(u, 0.0, 0.02 * k, path.points[0].v_ref_mps, planner);
    in.race_control.v_max_mps = 50.0;
    in.race_control.stop_request = true;
    EXPECT_EQ(planner.Step(in, &path), PathStatus::kStopping);
    u += path.points[0].v_ref_mps * 0.02;
  }
  EXPECT_EQ(path.points[0].v_ref_mps, 0.0);
}

TEST_F(PlannerTest, StaleLocalizationAndRemoteTimeoutStop) {
  OnlinePlannerOptions o;
  OnlinePlanner planner({*line_}, *params_, o);
  LocalPath path;
  PlannerInput in = InputAt(400.0, 0.0, 5.0, 75.0, planner);
  planner.Step(in, &path);
  const double v_before = path.points[0].v_ref_mps;
  // 0.19 s old: still fine; 0.21 s: stop along the path with the stop ramp.
  in.now_s = 5.19;
  in.race_control.t_s = 5.19;
  EXPECT_NE(planner.Step(in, &path), PathStatus::kLocalizationStale);
  in.now_s = 5.21;
  in.race_control.t_s = 5.21;
  EXPECT_EQ(planner.Step(in, &path), PathStatus::kLocalizationStale);
  EXPECT_LT(path.points[0].v_ref_mps, v_before);
  EXPECT_GE(path.points[0].v_ref_mps, v_before - o.stop_decel_mps2 * 0.21 - 1e-9);
  EXPECT_LE(path.points[static_cast<std::size_t>(path.size - 1)].v_ref_mps,
            std::max(0.0, path.points[0].v_ref_mps - o.stop_decel_mps2 * o.horizon_s) + 1e-9);
  // Fresh localization but race control silent for more than 5 s: stop.
  OnlinePlanner planner2({*line_}, *params_, o);
  PlannerInput r = InputAt(400.0, 0.0, 20.0, 75.0, planner2);
  r.race_control.t_s = 14.9;
  EXPECT_EQ(planner2.Step(r, &path), PathStatus::kStopping);
  r.race_control.t_s = 15.1;
  r.now_s = r.pose.t_s = 20.02;
  EXPECT_NE(planner2.Step(r, &path), PathStatus::kStopping);
}

TEST_F(PlannerTest, RacelineSwitchBlendsWithoutAJump) {
  // Second raceline: the first shifted 3 m to the left along its normals.
  Raceline shifted = *line_;
  for (RacelinePoint& p : shifted.points) {
    p.x_m -= 3.0 * std::sin(p.psi_rad);
    p.y_m += 3.0 * std::cos(p.psi_rad);
  }
  ComputeGeometry(&shifted);
  OnlinePlannerOptions o;
  OnlinePlanner planner({*line_, shifted}, *params_, o);
  LocalPath path;
  double u = 600.0;
  double prev_y = 0.0;
  for (int k = 0; k < 250; ++k) {
    const double t = 0.02 * k;
    PlannerInput in = InputAt(u, 0.0, t, 70.0, planner);  // the car stays on line 0
    in.race_control.raceline_index = t >= 1.0 ? 1 : 0;
    const PathStatus st = planner.Step(in, &path);
    if (k > 0) {
      EXPECT_EQ(st, PathStatus::kOk) << "t " << t;  // the switch is not a loss of the line
    }
    // Offset of the path point 1 s ahead, seen from the car (lateral in B): starts at 0 and
    // moves to +3 m smoothly, never more than a few centimetres per cycle.
    const double y1 = path.points[20].y_m;
    if (k > 0) {
      EXPECT_LT(std::abs(y1 - prev_y), 0.1) << "t " << t;
    }
    prev_y = y1;
    if (t >= 1.0) {
      EXPECT_EQ(path.raceline_index, 1);
    }
    // The first point stays continuous at the switch (weight 0 at the start of the blend).
    if (k == 50) {
      EXPECT_NEAR(path.points[0].y_m, 0.0, 1e-6);
    }
    u += 70.0 * 0.02;
  }
  // After the blend the path is the new line: 3 m to the left of the car.
  EXPECT_NEAR(path.points[0].y_m, 3.0, 0.05);
  EXPECT_NEAR(path.cross_track_error_m, -3.0, 0.05);
}

TEST_F(PlannerTest, CycleAllocatesNothing) {
  Raceline shifted = *line_;
  for (RacelinePoint& p : shifted.points) p.x_m += 1.0;
  OnlinePlanner planner({*line_, shifted}, *params_);
  LocalPath path;
  PlannerInput in = InputAt(100.0, 0.5, 0.0, 80.0, planner);
  planner.Step(in, &path);
  const long before = test::AllocationCount();
  double u = 100.0;
  for (int k = 1; k < 500; ++k) {
    PlannerInput q = InputAt(u, 0.5, 0.02 * k, 80.0, planner);  // InputAt itself does not allocate
    q.race_control.flag = k > 100 ? TrackFlag::kYellow : TrackFlag::kGreen;
    q.race_control.raceline_index = k > 200 ? 1 : 0;
    if (k == 300) q.pose.x_m += 500.0;  // a jump: global search
    planner.Step(q, &path);
    u += 80.0 * 0.02;
  }
  EXPECT_EQ(test::AllocationCount() - before, 0);
}

TEST_F(PlannerTest, NoPathOnNonFinitePose) {
  OnlinePlanner planner({*line_}, *params_);
  LocalPath path;
  PlannerInput in = InputAt(100.0, 0.0, 0.0, 80.0, planner);
  in.pose.x_m = std::nan("");
  EXPECT_EQ(planner.Step(in, &path), PathStatus::kNoPath);
  EXPECT_EQ(path.size, 0);
  // No valid localization ever: no path; once valid, a later invalid pose stops along the path.
  PlannerInput none = InputAt(100.0, 0.0, 0.0, 80.0, planner);
  none.pose.valid = false;
  EXPECT_EQ(planner.Step(none, &path), PathStatus::kNoPath);
  PlannerInput ok = InputAt(100.0, 0.0, 0.02, 80.0, planner);
  EXPECT_NE(planner.Step(ok, &path), PathStatus::kNoPath);
  ok.now_s = ok.race_control.t_s = 0.04;
  ok.pose.valid = false;
  EXPECT_EQ(planner.Step(ok, &path), PathStatus::kLocalizationStale);
  EXPECT_EQ(path.size, 51);
}

TEST_F(PlannerTest, RejectsDecelerationsBeyondFriction) {
  OnlinePlannerOptions o;
  o.stop_decel_mps2 = 20.0;  // above 1.6 g
  std::string err;
  EXPECT_FALSE(o.IsValid(*params_, &err));
  EXPECT_NE(err.find("stop_decel_mps2"), std::string::npos);
  EXPECT_THROW(OnlinePlanner({*line_}, *params_, o), std::runtime_error);
}

}  // namespace
}  // namespace chicane::planning
