chicane_test(planning_test
  SOURCES track_test.cpp
  DEPS chicane_planning)
