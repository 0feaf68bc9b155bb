chicane_test(identification_test
  SOURCES log_reader_test.cpp conditioning_fits_test.cpp identify_sim_test.cpp
  DEPS chicane_identification chicane_sim)

# The same many-seed checks over 100 seeds (about a minute): ctest -L slow.
chicane_test(identification_slow_test
  SOURCES identify_sim_test.cpp
  DEPS chicane_identification chicane_sim
  LABELS slow)
target_compile_definitions(identification_slow_test PRIVATE CHICANE_IDENTIFICATION_SEEDS=100)
