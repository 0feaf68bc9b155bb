# Benchmarks of the simulator (Google Benchmark; not run by ctest).
