chicane_test(sim_test
  SOURCES integrator_test.cpp plant_test.cpp scheduler_test.cpp sim_config_test.cpp
  DEPS chicane_sim)
