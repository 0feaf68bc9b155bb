#pragma once
// The state estimate every controller consumes. Frames: W track ENU, B body at the CoG.

namespace chicane::estimation {

struct StateEstimate {
  double t_s = 0.0;             ///< time of validity
  double x_m = 0.0;             ///< p_WB_W x
  double y_m = 0.0;             ///< p_WB_W y
  double psi_rad = 0.0;         ///< yaw psi_WB
  double vx_mps = 0.0;          ///< v_WB_B x
  double vy_mps = 0.0;          ///< v_WB_B y
  double yaw_rate_radps = 0.0;  ///< r
  double ax_mps2 = 0.0;         ///< body-frame specific force x (accelerometer)
  double ay_mps2 = 0.0;         ///< body-frame specific force y (accelerometer)
  double steer_rad = 0.0;       ///< measured road-wheel steering angle
  double engine_speed_rpm = 0.0;
  int gear = 0;                 ///< engaged gear reported by the car
  bool valid = false;           ///< false: no estimate yet, or localization lost
  bool dead_reckoned = false;   ///< true: propagated without fresh localization
};

}  // namespace chicane::estimation
