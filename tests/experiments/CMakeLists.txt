chicane_test(experiments_test
  SOURCES paired_stats_test.cpp ab_runner_test.cpp
  DEPS chicane_experiments)
# The runner test drives the real `chicane sim` in child processes.
add_dependencies(experiments_test chicane)
target_compile_definitions(experiments_test PRIVATE CHICANE_EXE="$<TARGET_FILE:chicane>")
