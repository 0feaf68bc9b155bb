// Closed quintic spline: interpolation, continuity through the fourth derivative including the
// wrap at the start/finish line, and accuracy on a circle (analytic curvature).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planning/quintic_spline.h"
#include "planning/raceline.h"

namespace chicane::planning {
namespace {

Raceline Circle(double r, int n, double v) {
  Raceline line;
  line.source = "circle";
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    RacelinePoint p;
    p.x_m = r * std::cos(a);
    p.y_m = r * std::sin(a);
    p.v_ref_mps = v + std::sin(a);
    line.points.push_back(p);
  }
  ComputeGeometry(&line);
  return line;
}

TEST(QuinticSplineTest, InterpolatesTheKnots) {
  const Raceline line = LoadRacelineCsv(DefaultRacelineFile());
  const ClosedQuinticSpline sp(line);
  ASSERT_EQ(sp.num_segments(), static_cast<int>(line.points.size()));
  int seg = -1;
  for (int i = 0; i < sp.num_segments(); ++i) {
    const SplineSample s = sp.Evaluate(sp.knot(i), &seg);
    EXPECT_NEAR(s.x_m, line.points[static_cast<std::size_t>(i)].x_m, 1e-9);
    EXPECT_NEAR(s.y_m, line.points[static_cast<std::size_t>(i)].y_m, 1e-9);
    EXPECT_NEAR(s.v_ref_mps, line.points[static_cast<std::size_t>(i)].v_ref_mps, 1e-9);
  }
  EXPECT_NEAR(sp.length(), line.length_m, 1e-6);
}

TEST(QuinticSplineTest, ContinuousThroughTheFourthDerivativeIncludingTheWrap) {
  const Raceline line = LoadRacelineCsv(DefaultRacelineFile());
  const ClosedQuinticSpline sp(line);
  // Left limit from the previous segment at t = 1 (u just below the knot), right limit at t = 0.
  // Each side is a polynomial, so the gap between the two limits is the jump plus the derivative
  // of the next order times eps.
  const double eps = 1e-7;
  double worst[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i <= sp.num_segments(); ++i) {
    const double u = i < sp.num_segments() ? sp.knot(i) : sp.length();  // last: the wrap to u = 0
    for (int order = 0; order <= 4; ++order) {
      int s1 = -1, s2 = -1;
      const Eigen::Vector2d left = sp.Derivative(u - eps, order, &s1);
      const Eigen::Vector2d right = sp.Derivative(u + eps, order, &s2);
      ASSERT_NE(s1, s2);  // really two segments
      worst[order] = std::max(worst[order], (left - right).norm());
    }
  }
  EXPECT_LT(worst[0], 1e-6);  // m
  EXPECT_LT(worst[1], 1e-6);  // unit tangent scale
  EXPECT_LT(worst[2], 1e-6);  // 1/m
  EXPECT_LT(worst[3], 1e-6);
  EXPECT_LT(worst[4], 1e-5);
  // The first derivative has unit length to within the chord/arc difference (3 m steps).
  int seg = -1;
  for (double u = 0.0; u < sp.length(); u += 7.3) {
    const SplineSample s = sp.Evaluate(u, &seg);
    EXPECT_NEAR(std::hypot(s.dx, s.dy), 1.0, 1e-3);
  }
}

TEST(QuinticSplineTest, CircleRadiusAndCurvatureAreExact) {
  const double r = 100.0;
  const ClosedQuinticSpline sp(Circle(r, 200, 30.0));  // 3.1 m steps
  int seg = -1;
  for (double u = 0.0; u < sp.length(); u += 0.37) {
    const SplineSample s = sp.Evaluate(u, &seg);
    EXPECT_NEAR(std::hypot(s.x_m, s.y_m), r, 1e-7);
    EXPECT_NEAR(s.kappa_radpm, 1.0 / r, 1e-8);
    // Heading: tangent perpendicular to the radius, counter-clockwise.
    EXPECT_NEAR(std::cos(s.psi_rad) * s.x_m + std::sin(s.psi_rad) * s.y_m, 0.0, 1e-6);
  }
}

TEST(QuinticSplineTest, RejectsOpenLines) {
  Raceline line = Circle(100.0, 50, 30.0);
  line.closed = false;
  EXPECT_THROW(ClosedQuinticSpline{line}, std::runtime_error);
}

}  // namespace
}  // namespace chicane::planning
