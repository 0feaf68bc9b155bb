// The AutoDiff Jacobian against central differences, and double vs AutoDiff values.
#include <gtest/gtest.h>

#include <random>

#include "model_test_util.h"

namespace chicane::models {
namespace {

using testing::DefaultParams;
constexpr int kNu = 4;  // steer, throttle, brake front, brake rear
constexpr int kNd = kNumStates + kNu;
using AD = AutoDiff<kNd>;

struct Point {
  StateVector<double> x;
  Eigen::Matrix<double, kNu, 1> u;
  int gear;
};

Point RandomPoint(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Point pt;
  pt.x << 100 * U(rng), 100 * U(rng), 3 * U(rng), 45 + 35 * U(rng), 0.8 * U(rng), 0.3 * U(rng),
      0.1 * U(rng), 50 + 40 * U(rng), 400 + 300 * U(rng), 400 + 300 * U(rng);
  // Commands inside the actuator limits, away from the clamps (central differences straddle kinks).
  pt.u << pt.x[kSteer] + 0.005 * U(rng), 50 + 40 * U(rng), 500 + 300 * U(rng), 500 + 300 * U(rng);
  pt.gear = 4 + static_cast<int>(2.0 * (U(rng) + 1.0) / 2.0);
  return pt;
}

StateVector<double> Eval(const VehicleParams& p, const StateVector<double>& x,
                         const Eigen::Matrix<double, kNu, 1>& u, int gear) {
  Input<double> in;
  in.steer_cmd_rad = u[0];
  in.throttle_cmd_pct = u[1];
  in.brake_front_cmd_kPa = u[2];
  in.brake_rear_cmd_kPa = u[3];
  in.gear = gear;
  StateVector<double> d;
  ComputeStateDerivative(p, x, in, Road<double>{0.05, 1.0}, &d);
  return d;
}

TEST(Derivatives, AutoDiffJacobianMatchesCentralDifferences) {
  const VehicleParams p = DefaultParams();
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const Point pt = RandomPoint(rng);
    StateVector<AD> xa;
    for (int i = 0; i < kNumStates; ++i) xa[i] = AD(pt.x[i], kNd, i);
    Input<AD> ua;
    ua.steer_cmd_rad = AD(pt.u[0], kNd, kNumStates + 0);
    ua.throttle_cmd_pct = AD(pt.u[1], kNd, kNumStates + 1);
    ua.brake_front_cmd_kPa = AD(pt.u[2], kNd, kNumStates + 2);
    ua.brake_rear_cmd_kPa = AD(pt.u[3], kNd, kNumStates + 3);
    ua.gear = pt.gear;
    StateVector<AD> da;
    ComputeStateDerivative(p, xa, ua, Road<AD>{AD(0.05), AD(1.0)}, &da);

    for (int j = 0; j < kNd; ++j) {
      StateVector<double> xp = pt.x, xm = pt.x;
      Eigen::Matrix<double, kNu, 1> up = pt.u, um = pt.u;
      double h;
      if (j < kNumStates) {
        h = 1e-6 * std::max(1.0, std::abs(pt.x[j]));
        xp[j] += h;
        xm[j] -= h;
      } else {
        h = 1e-6 * std::max(1.0, std::abs(pt.u[j - kNumStates]));
        up[j - kNumStates] += h;
        um[j - kNumStates] -= h;
      }
      const StateVector<double> fd = (Eval(p, xp, up, pt.gear) - Eval(p, xm, um, pt.gear)) / (2 * h);
      for (int i = 0; i < kNumStates; ++i) {
        const double ad = da[i].derivatives()[j];
        EXPECT_NEAR(ad, fd[i], 1e-5 * std::max(1.0, std::abs(fd[i])))
            << "d f[" << i << "] / d z[" << j << "], trial " << trial;
      }
    }
  }
}

TEST(Derivatives, DoubleAndAutoDiffGiveIdenticalValues) {
  const VehicleParams p = DefaultParams();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    Point pt = RandomPoint(rng);
    if (trial % 4 == 0) pt.x[kVx] = 3.0 * (trial % 3);  // the kinematic blend and standstill too
    const StateVector<double> d = Eval(p, pt.x, pt.u, pt.gear);
    StateVector<AD> xa;
    for (int i = 0; i < kNumStates; ++i) xa[i] = AD(pt.x[i], kNd, i);
    Input<AD> ua;
    ua.steer_cmd_rad = pt.u[0];
    ua.throttle_cmd_pct = pt.u[1];
    ua.brake_front_cmd_kPa = pt.u[2];
    ua.brake_rear_cmd_kPa = pt.u[3];
    ua.gear = pt.gear;
    StateVector<AD> da;
    ComputeStateDerivative(p, xa, ua, Road<AD>{AD(0.05), AD(1.0)}, &da);
    for (int i = 0; i < kNumStates; ++i) EXPECT_DOUBLE_EQ(da[i].value(), d[i]) << i;
  }
}

TEST(Derivatives, StandstillIsAnEquilibriumAndBrakesHoldTheCar) {
  const VehicleParams p = DefaultParams();
  StateVector<double> x = StateVector<double>::Zero();
  x[kBrakeFront] = x[kBrakeRear] = 1000.0;
  Input<double> u;
  u.brake_front_cmd_kPa = u.brake_rear_cmd_kPa = 1000.0;
  StateVector<double> d;
  ComputeStateDerivative(p, x, u, Road<double>{}, &d);
  EXPECT_TRUE(d.allFinite());
  EXPECT_NEAR(d.norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace chicane::models
