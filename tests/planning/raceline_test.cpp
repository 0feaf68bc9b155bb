// Raceline CSV: round trip, geometry recomputed from the points (analytic circle), rejections.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "planning/raceline.h"

namespace chicane::planning {
namespace {

Raceline Circle(double r, int n) {
  Raceline line;
  line.source = "circle";
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    RacelinePoint p;
    p.x_m = r * std::cos(a);
    p.y_m = r * std::sin(a);
    p.v_ref_mps = 40.0 + 5.0 * std::sin(a);
    p.bank_rad = 0.1;
    line.points.push_back(p);
  }
  ComputeGeometry(&line);
  return line;
}

TEST(RacelineTest, GeometryOfACircle) {
  const double r = 150.0;
  const int n = 300;
  const Raceline line = Circle(r, n);
  const double chord = 2.0 * r * std::sin(std::numbers::pi / n);
  EXPECT_NEAR(line.length_m, n * chord, 1e-9);
  for (int i = 0; i < n; ++i) {
    const RacelinePoint& p = line.points[static_cast<std::size_t>(i)];
    EXPECT_NEAR(p.s_m, i * chord, 1e-9);
    // Counter-clockwise: heading = angle + 90 deg; discrete curvature 2 / (r (1 + cos(step))).
    const double a = 2.0 * std::numbers::pi * i / n;
    EXPECT_NEAR(std::remainder(p.psi_rad - (a + 0.5 * std::numbers::pi), 2.0 * std::numbers::pi), 0.0, 1e-9);
    EXPECT_NEAR(p.kappa_radpm, 2.0 / (r * (1.0 + std::cos(2.0 * std::numbers::pi / n))), 1e-9);
  }
}

TEST(RacelineTest, CsvRoundTrip) {
  const Raceline line = Circle(120.0, 200);
  const std::string path = ::testing::TempDir() + "chicane_raceline_roundtrip.csv";
  WriteRacelineCsv(line, path);
  const Raceline back = LoadRacelineCsv(path);
  ASSERT_EQ(back.points.size(), line.points.size());
  for (std::size_t i = 0; i < line.points.size(); ++i) {
    EXPECT_NEAR(back.points[i].x_m, line.points[i].x_m, 1e-6);
    EXPECT_NEAR(back.points[i].y_m, line.points[i].y_m, 1e-6);
    EXPECT_NEAR(back.points[i].v_ref_mps, line.points[i].v_ref_mps, 1e-4);
    EXPECT_NEAR(back.points[i].bank_rad, 0.1, 1e-6);
    EXPECT_NEAR(back.points[i].kappa_radpm, line.points[i].kappa_radpm, 1e-6);
  }
  // ax from the speeds: (v_{i+1}^2 - v_i^2) / (2 ds).
  const double ds = back.points[1].s_m - back.points[0].s_m;
  EXPECT_NEAR(back.points[0].ax_mps2,
              (std::pow(back.points[1].v_ref_mps, 2) - std::pow(back.points[0].v_ref_mps, 2)) / (2.0 * ds), 1e-9);
}

void ExpectLoadError(const std::string& name, const std::string& text, const std::string& fragment) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  try {
    LoadRacelineCsv(path);
    FAIL() << "no exception for " << name;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(RacelineTest, RejectsBadFiles) {
  std::string good = "x_m,y_m,v_ref_mps\n";
  for (int i = 0; i < 20; ++i) good += std::to_string(10 * i) + ",0,30\n";
  ExpectLoadError("rl_nohdr.csv", "1,2,3\n4,5,6\n", "header");
  ExpectLoadError("rl_cols.csv", "x_m,y_m,speed\n1,2,3\n", "x_m, y_m or v_ref_mps");
  ExpectLoadError("rl_neg.csv", good + "300,0,-1\n", ":22: negative v_ref_mps");
  ExpectLoadError("rl_text.csv", good + "310,zero,1\n", ":22: column 2: not a number");
  ExpectLoadError("rl_dup.csv", good + "190,0,30\n", ":22: duplicate");
  ExpectLoadError("rl_few.csv", "x_m,y_m,v_ref_mps\n1,0,1\n2,0,1\n", "at least 10");
}

}  // namespace
}  // namespace chicane::planning
