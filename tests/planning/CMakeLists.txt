chicane_test(planning_test
  SOURCES track_test.cpp min_curvature_test.cpp quintic_spline_test.cpp speed_profile_test.cpp online_planner_test.cpp raceline_test.cpp
  DEPS chicane_planning chicane_alloc_counter)
