chicane_benchmark(actuation_benchmark
  SOURCES actuation_benchmark.cpp
  DEPS chicane_actuation)
