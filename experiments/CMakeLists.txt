# experiments/: library target added with its first sources (see docs/architecture.md).
# chicane_experiments: A/B comparison of controllers (`chicane ab`): paired statistics and the
# process runner that drives `chicane sim` (experiments/ab/).
chicane_library(chicane_experiments
  SOURCES ab/paired_stats.cpp ab/ab_runner.cpp
  DEPS nlohmann_json::nlohmann_json)
