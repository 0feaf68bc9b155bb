#include "models/vehicle_params.h"

#include <gtest/gtest.h>

namespace chicane::models {
namespace {

TEST(VehicleParams, DefaultFileLoadsAndValidates) {
  const VehicleParams p = LoadVehicleParams(DefaultVehicleFile());
  std::string error;
  EXPECT_TRUE(p.IsValid(&error)) << error;
  EXPECT_DOUBLE_EQ(p.mass_kg, 790.0);
  EXPECT_EQ(p.num_gears(), 6);
}

}  // namespace
}  // namespace chicane::models
