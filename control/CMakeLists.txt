# control/: the Controller interface, pure pursuit, speed PID, gear shifting, the baseline, the NMPC,
# and the safety supervisor.
chicane_library(chicane_control
  SOURCES command.cpp pid.cpp pure_pursuit.cpp longitudinal_controller.cpp gear_shifter.cpp
          baseline_controller.cpp controller_config.cpp supervisor.cpp supervisor_config.cpp
  DEPS chicane_common chicane_models chicane_estimation yaml-cpp)
add_subdirectory(mpc)
add_subdirectory(bench)
