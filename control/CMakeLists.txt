# control/: the Controller interface, pure pursuit, speed PID, gear shifting, the baseline, the NMPC,
# and the safety supervisor.
chicane_library(chicane_control
  SOURCES command.cpp
  DEPS chicane_models)
