# Benchmarks of the simulator (Google Benchmark; not run by ctest). See sim_benchmark.cpp.
chicane_benchmark(sim_benchmark
  SOURCES sim_benchmark.cpp
  DEPS chicane_sim)
