# Benchmarks of the baseline controller, the supervisor and the closed loop (Google Benchmark;
# not run by ctest). See control_benchmark.cpp.
chicane_benchmark(control_benchmark
  SOURCES control_benchmark.cpp
  DEPS chicane_closed_loop chicane_control)
