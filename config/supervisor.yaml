# The safety supervisor (control/supervisor.h). Paper values where the paper gives them
# (REFERENCE.md section 2); the rest are ours, with the reason beside each.
heartbeats:
  localization_timeout_s: 0.2     # paper (planner's localization timeout)
  path_timeout_s: 0.2             # paper's trajectory timeout
  joystick_timeout_s: 5.0         # paper
  monitor_joystick: true          # the simulated base station sends a heartbeat at 20 Hz
cross_track_error_max_m: 3.5      # paper's lateral error threshold: stop beyond it
yellow_speed_mps: 35.7632         # 80 mph (paper: the planner caps v_ref at 80 mph on yellow)
caution_decel_mps2: 6.0           # OURS: the yellow cap ramps down at the planner's rate (a step would brake at the limit)
# What localization loss does: controlled_stop (ours, default: keep tracking the raceline on
# dead reckoning, decelerate inside the friction ellipse) or brake_hold_steering (the paper's car:
# maximum brake, steering held at its last value).
localization_loss: controlled_stop
stop:
  decel_max_mps2: 8.0             # OURS: ~0.8 g on a straight, well inside the tyres' ~1.6 g (av24.yaml D)
  decel_min_mps2: 2.0             # OURS: a stop always decelerates at least this much
  lateral_accel_max_mps2: 16.0    # OURS: the ellipse's lateral semi-axis; the paper's car measured 18 m/s^2
  emergency_brake_kPa: 1800.0     # paper's maximum brake command
  standstill_speed_mps: 0.5       # below: stopped, controlled shutdown
  standstill_brake_kPa: 600.0     # OURS: holding pressure at standstill
  path_spacing_m: 2.0             # stop path: raceline points at least this far apart (256 points = 512 m)
event_capacity: 512
