#pragma once
// What every controller returns, and its status. Steering is the road-wheel angle: the steering
// ratio is applied only in actuation/.

#include <cstdint>

namespace chicane::control {

struct Command {
  double steer_rad = 0.0;            ///< road-wheel angle, positive left
  double throttle_pct = 0.0;         ///< [0, 100] of pedal
  double brake_front_kPa = 0.0;      ///< DBCs with one brake pressure use the front value
  double brake_rear_kPa = 0.0;
  int gear = 1;                      ///< requested gear, 0 = neutral
};

enum class StatusCode : std::uint8_t {
  kOk,
  kDegraded,       ///< running, with reduced quality (e.g. solver hit its cap, result still usable)
  kFallback,       ///< this cycle's command came from the fallback controller
  kStopRequested,  ///< the controller asks the supervisor for a controlled stop
  kFailed,         ///< no usable command
};

const char* ToString(StatusCode c);

struct Status {
  StatusCode code = StatusCode::kOk;
  const char* reason = "";  ///< static string: real-time code does not build messages
};

}  // namespace chicane::control
