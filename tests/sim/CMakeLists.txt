chicane_test(sim_test
  SOURCES integrator_test.cpp plant_test.cpp scheduler_test.cpp sim_config_test.cpp maneuver_test.cpp
  DEPS chicane_sim)

# Its own program: it replaces operator new and (without ASan) malloc for the whole process.
chicane_test(sim_allocation_test
  SOURCES allocation_test.cpp
  DEPS chicane_sim)
