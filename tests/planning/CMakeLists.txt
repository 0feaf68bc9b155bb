chicane_test(planning_test
  SOURCES track_test.cpp min_curvature_test.cpp
  DEPS chicane_planning)
