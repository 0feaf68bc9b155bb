chicane_benchmark(identification_benchmark
  SOURCES identify_benchmark.cpp
  DEPS chicane_identification chicane_sim)
