# Column map of the project's own log schema (what `chicane sim` writes to DIR/log.csv). The same
# mapping is built in (`chicane identify LOG` without --map); this file states it explicitly, and
# here every listed column must exist in the log.
name: chicane native log
delimiter: ","
signals:
  time: {column: time_s, unit: s}
  vx: {column: vx_mps, unit: mps}
  vy: {column: vy_mps, unit: mps}                  # at the CoG
  yaw_rate: {column: yaw_rate_radps, unit: radps}
  ax: {column: ax_mps2, unit: mps2}                # accelerometer specific force, body x
  ay: {column: ay_mps2, unit: mps2}                # accelerometer specific force, body y
  steering: {column: steer_rad, unit: rad, at: road_wheel, source: measured}
  steering_command: {column: steer_cmd_rad, unit: rad}  # used with --steering-source command
  throttle: {column: throttle_pct, unit: pct}
  brake_front: {column: brake_front_kPa, unit: kPa}
  brake_rear: {column: brake_rear_kPa, unit: kPa}
  gear: {column: gear, unit: count}
vy_reference_x_m: 0.0
accelerometer_x_m: 0.0
lateral_acceleration_kind: specific_force
