# The Raptor emulator (sim/raptor_emulator.h): its own target so that it depends on actuation/
# only, and the closed loop can link it without pulling sim's plant into actuation's tests.
chicane_library(chicane_raptor_emulator
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/raptor_emulator.cpp
  DEPS chicane_actuation)
