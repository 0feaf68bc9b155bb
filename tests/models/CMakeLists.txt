chicane_test(models_test
  SOURCES vehicle_params_test.cpp single_track_smoke_test.cpp
  DEPS chicane_models)
