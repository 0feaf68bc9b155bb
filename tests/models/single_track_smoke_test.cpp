#include "models/single_track.h"

#include <gtest/gtest.h>

namespace chicane::models {
namespace {

TEST(SingleTrack, CompilesForDoubleAndAutoDiff) {
  const VehicleParams p = LoadVehicleParams(DefaultVehicleFile());
  StateVector<double> x = StateVector<double>::Zero();
  x[kVx] = 30.0;
  Input<double> u;
  u.steer_cmd_rad = 0.01;
  u.throttle_cmd_pct = 20.0;
  u.gear = 3;
  StateVector<double> xdot;
  ComputeStateDerivative(p, x, u, Road<double>{}, &xdot);
  EXPECT_TRUE(xdot.allFinite());

  using AD = AutoDiff<kNumStates>;
  StateVector<AD> xa;
  for (int i = 0; i < kNumStates; ++i) xa[i] = AD(x[i], kNumStates, i);
  Input<AD> ua;
  ua.steer_cmd_rad = 0.01;
  ua.throttle_cmd_pct = 20.0;
  ua.gear = 3;
  StateVector<AD> xdota;
  ComputeStateDerivative(p, xa, ua, Road<AD>{}, &xdota);
  for (int i = 0; i < kNumStates; ++i) EXPECT_DOUBLE_EQ(xdota[i].value(), xdot[i]);
}

}  // namespace
}  // namespace chicane::models
