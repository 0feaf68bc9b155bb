#pragma once
// The one place where the road-wheel steering angle and the steering-wheel angle the Raptor's DBC
// carries are converted into each other (used by the Raptor interface and by the Raptor emulator).

#include <numbers>

namespace chicane::actuation {

/// steering_ratio = steering-wheel angle / road-wheel angle (15 on the AV-24, config/av24.yaml).
constexpr double RoadWheelRadToSteeringWheelDeg(double road_wheel_rad, double steering_ratio) noexcept {
  return road_wheel_rad * (180.0 / std::numbers::pi) * steering_ratio;
}

constexpr double SteeringWheelDegToRoadWheelRad(double steering_wheel_deg, double steering_ratio) noexcept {
  return steering_wheel_deg * (std::numbers::pi / 180.0) / steering_ratio;
}

}  // namespace chicane::actuation
