# The closed loop of `chicane sim` (sim/closed_loop.h): planner, supervisor, controller, the CAN path
# (actuation/ Raptor interface and the Raptor emulator) and the plant.
# Its own target so that chicane_sim stays free of control/ and planning/.
chicane_library(chicane_closed_loop
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/closed_loop.cpp
  DEPS chicane_sim chicane_control chicane_planning chicane_estimation chicane_raptor_emulator chicane_actuation)
