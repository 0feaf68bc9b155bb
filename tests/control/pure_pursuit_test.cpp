#include "control/pure_pursuit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "path_fixtures.h"

namespace chicane::control {
namespace {

using testing::CirclePath;
using testing::StraightPath;

TEST(PurePursuit, LookaheadFollowsThePapersLaw) {
  PurePursuit pp(PurePursuitOptions{});
  EXPECT_DOUBLE_EQ(pp.LookaheadDistance(0.0), 15.0);
  EXPECT_DOUBLE_EQ(pp.LookaheadDistance(10.0), 15.0 + 6.3);
  EXPECT_DOUBLE_EQ(pp.LookaheadDistance(30.0), 27.0);  // 15 + 18.9 = 33.9 capped
  EXPECT_DOUBLE_EQ(pp.LookaheadDistance(-5.0), 15.0);
}

TEST(PurePursuit, OnACircleGivesTheCirclesKinematicSteeringAngle) {
  // Car tangent to a circle of radius R: the chord of length l_d makes sin(alpha) = l_d / (2R),
  // so delta = atan(2 L sin(alpha) / l_d) = atan(L / R) exactly (up to the chord sagitta of the
  // 0.25 m point spacing, (0.25)^2 / (8 R) ~ 4e-5 m).
  PurePursuit pp(PurePursuitOptions{});
  const double L = 2.9718;
  for (double R : {150.0, 300.0, -250.0}) {
    for (double v : {0.0, 10.0, 40.0}) {
      const planning::LocalPath path = CirclePath(R, 0.25, 240, 50.0);
      const PurePursuitResult r = pp.Compute(path, v);
      ASSERT_TRUE(r.valid);
      EXPECT_FALSE(r.path_too_short);
      EXPECT_NEAR(r.lookahead_used_m, pp.LookaheadDistance(v), 1e-9);
      EXPECT_NEAR(r.steer_rad, std::atan(L / R), 2e-6) << "R " << R << " v " << v;
      // The lookahead point is on the circle.
      EXPECT_NEAR(std::hypot(r.lookahead_x_m, r.lookahead_y_m - R), std::abs(R), 1e-4);
    }
  }
}

TEST(PurePursuit, OffsetStraightLineByHand) {
  // Line y = 3 m, v = 0: L_d = 15, sin(alpha) = 3/15 = 0.2, delta = atan(2 * 2.9718 * 0.2 / 15).
  PurePursuit pp(PurePursuitOptions{});
  const PurePursuitResult r = pp.Compute(StraightPath(3.0, 1.0, 60, 10.0), 0.0);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.lookahead_x_m, std::sqrt(225.0 - 9.0), 1e-12);
  EXPECT_NEAR(r.lookahead_y_m, 3.0, 1e-12);
  EXPECT_NEAR(r.steer_rad, std::atan(2.0 * 2.9718 * 0.2 / 15.0), 1e-12);
  EXPECT_NEAR(r.lookahead_angle_rad, std::asin(0.2), 1e-12);
}

TEST(PurePursuit, GainScalesTheAngle) {
  PurePursuitOptions o;
  o.steering_gain = 0.5;
  PurePursuit pp(o);
  const PurePursuitResult r = pp.Compute(StraightPath(-3.0, 1.0, 60, 10.0), 0.0);
  EXPECT_NEAR(r.steer_rad, -0.5 * std::atan(2.0 * 2.9718 * 0.2 / 15.0), 1e-12);
}

TEST(PurePursuit, ClampsAtTheRoadWheelLimit) {
  PurePursuit pp(PurePursuitOptions{});
  // 14 m to the left: alpha ~ 69 deg, unclamped delta = atan(2 * 2.97 * 0.93 / 15) = 0.35 rad.
  const PurePursuitResult r = pp.Compute(StraightPath(14.0, 0.5, 200, 10.0), 0.0);
  EXPECT_GT(r.steer_unclamped_rad, 0.3);
  EXPECT_DOUBLE_EQ(r.steer_rad, 0.26762);
  EXPECT_NEAR(0.26762, 230.0 / 15.0 * M_PI / 180.0, 1e-5);
}

TEST(PurePursuit, OptionalFrictionLimitAtSpeed) {
  PurePursuitOptions o;
  o.friction_limit_lateral_accel_mps2 = 15.0;
  PurePursuit pp(o);
  // At 50 m/s: atan(L a / v^2) = atan(2.9718 * 15 / 2500).
  EXPECT_NEAR(pp.SteerLimit(50.0), std::atan(2.9718 * 15.0 / 2500.0), 1e-15);
  EXPECT_DOUBLE_EQ(pp.SteerLimit(3.0), 0.26762);  // below friction_limit_min_speed_mps
  const PurePursuitResult r = pp.Compute(CirclePath(60.0, 0.5, 200, 50.0), 50.0);
  EXPECT_NEAR(r.steer_rad, std::atan(2.9718 * 15.0 / 2500.0), 1e-15);
  EXPECT_GT(r.steer_unclamped_rad, r.steer_rad);
}

TEST(PurePursuit, ShortPathAimsAtItsLastPoint) {
  PurePursuit pp(PurePursuitOptions{});
  const PurePursuitResult r = pp.Compute(StraightPath(0.5, 1.0, 9, 10.0), 0.0);  // x up to 8 m
  ASSERT_TRUE(r.valid);
  EXPECT_TRUE(r.path_too_short);
  const double d = std::hypot(8.0, 0.5);
  EXPECT_NEAR(r.lookahead_used_m, d, 1e-12);
  EXPECT_NEAR(r.steer_rad, std::atan(2.0 * 2.9718 * (0.5 / d) / d), 1e-12);
  EXPECT_LT(r.steer_rad, 0.26762);
}

TEST(PurePursuit, EmptyPathIsInvalid) {
  PurePursuit pp(PurePursuitOptions{});
  planning::LocalPath empty;
  EXPECT_FALSE(pp.Compute(empty, 10.0).valid);
}

TEST(PurePursuit, RejectsBadOptions) {
  PurePursuitOptions o;
  o.lookahead_max_m = 10.0;  // below the minimum
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lookahead_max_m"), std::string::npos);
  EXPECT_THROW(PurePursuit{o}, std::runtime_error);
}

}  // namespace
}  // namespace chicane::control
