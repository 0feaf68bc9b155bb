chicane_test(estimation_test
  SOURCES dead_reckoning_test.cpp
  DEPS chicane_estimation)
