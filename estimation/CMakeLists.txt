# estimation/: the StateEstimate the controllers consume; dead reckoning first, the ESKF later.
chicane_library(chicane_estimation
  SOURCES dead_reckoning.cpp
  DEPS chicane_models)
