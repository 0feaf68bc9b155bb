chicane_test(sim_test
  SOURCES integrator_test.cpp
  DEPS chicane_sim)
