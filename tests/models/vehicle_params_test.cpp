#include "models/vehicle_params.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace chicane::models {
namespace {

std::string DefaultText() {
  std::ifstream in(DefaultVehicleFile());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ErrorOf(const std::string& text) {
  try {
    LoadVehicleParamsFromString(text, "test.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

int LineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

TEST(VehicleParams, DefaultFileLoadsAndValidates) {
  const VehicleParams p = LoadVehicleParams(DefaultVehicleFile());
  std::string error;
  EXPECT_TRUE(p.IsValid(&error)) << error;
  EXPECT_DOUBLE_EQ(p.mass_kg, 790.0);
  EXPECT_DOUBLE_EQ(p.cg_to_front_axle_m, 1.724);
  EXPECT_NEAR(p.wheelbase_m(), 2.9718, 1e-3);
  EXPECT_EQ(p.num_gears(), 6);
  EXPECT_EQ(p.tyre_front.model, TyreModel::kPacejka);
  // The linear coefficients in the file are the Pacejka slopes B*C*D, as their comments say.
  EXPECT_NEAR(p.tyre_front.cornering_stiffness_per_load_per_rad,
              p.tyre_front.pacejka_B * p.tyre_front.pacejka_C * p.tyre_front.pacejka_D, 1e-9);
  EXPECT_NEAR(p.tyre_rear.cornering_stiffness_per_load_per_rad,
              p.tyre_rear.pacejka_B * p.tyre_rear.pacejka_C * p.tyre_rear.pacejka_D, 1e-9);
}

TEST(VehicleParams, DefaultConstructedIsInvalid) {
  std::string error;
  EXPECT_FALSE(VehicleParams{}.IsValid(&error));
  EXPECT_NE(error.find("mass_kg"), std::string::npos);
}

TEST(VehicleParams, UnknownKeyNamesFileLineAndKey) {
  const std::string text = Replace(DefaultText(), "  cg_height_m:", "  cg_hieght_m:");
  const std::string e = ErrorOf(text);
  EXPECT_NE(e.find("test.yaml:" + std::to_string(LineOf(text, "cg_hieght_m"))), std::string::npos) << e;
  EXPECT_NE(e.find("chassis.cg_hieght_m"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(VehicleParams, MissingKeyIsNamed) {
  std::string text = DefaultText();
  const auto begin = text.find("  yaw_inertia_kg_m2:");
  ASSERT_NE(begin, std::string::npos);
  text.erase(begin, text.find('\n', begin) + 1 - begin);
  const std::string e = ErrorOf(text);
  EXPECT_NE(e.find("chassis.yaw_inertia_kg_m2"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
}

TEST(VehicleParams, NonNumericNonFiniteAndOutOfRangeAreRejected) {
  {
    const std::string e = ErrorOf(Replace(DefaultText(), "mass_kg: 790.0", "mass_kg: heavy"));
    EXPECT_NE(e.find("chassis.mass_kg"), std::string::npos) << e;
    EXPECT_NE(e.find("not a number"), std::string::npos) << e;
  }
  {
    const std::string e = ErrorOf(Replace(DefaultText(), "mass_kg: 790.0", "mass_kg: .nan"));
    EXPECT_NE(e.find("chassis.mass_kg"), std::string::npos) << e;
  }
  {
    const std::string e = ErrorOf(Replace(DefaultText(), "pacejka_C: 2.2", "pacejka_C: 9.0"));
    EXPECT_NE(e.find("tyres.front.pacejka_C"), std::string::npos) << e;
    EXPECT_NE(e.find("outside"), std::string::npos) << e;
  }
  {
    const std::string e = ErrorOf(Replace(DefaultText(), "model: pacejka", "model: magic"));
    EXPECT_NE(e.find("tyres.front.model"), std::string::npos) << e;
  }
  {
    const std::string e =
        ErrorOf(Replace(DefaultText(), "gear_efficiencies: [0.91, 0.91, 0.91, 0.96, 0.96, 0.96]",
                        "gear_efficiencies: [0.91, 0.91]"));
    EXPECT_NE(e.find("powertrain.gear_efficiencies"), std::string::npos) << e;
  }
  {
    const std::string e = ErrorOf("chassis: [1, 2\n");
    EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
  }
}

TEST(VehicleParams, WrittenFileLoadsBackIdentically) {
  const VehicleParams p = LoadVehicleParams(DefaultVehicleFile());
  const VehicleParams q = LoadVehicleParamsFromString(VehicleParamsToYaml(p), "round-trip");
  EXPECT_EQ(VehicleParamsToYaml(p), VehicleParamsToYaml(q));
  EXPECT_DOUBLE_EQ(q.tyre_rear.pacejka_B, p.tyre_rear.pacejka_B);
  EXPECT_EQ(q.torque_curve_Nm, p.torque_curve_Nm);
}

}  // namespace
}  // namespace chicane::models
