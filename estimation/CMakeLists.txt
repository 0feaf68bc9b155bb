# estimation/: the StateEstimate the controllers consume; dead reckoning first, the ESKF later.
chicane_library(chicane_estimation DEPS chicane_models)
