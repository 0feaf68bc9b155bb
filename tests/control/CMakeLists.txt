chicane_test(control_test
  SOURCES pure_pursuit_test.cpp longitudinal_test.cpp baseline_controller_test.cpp
          supervisor_test.cpp
  DEPS chicane_control chicane_alloc_counter)
