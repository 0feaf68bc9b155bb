chicane_test(actuation_test
  SOURCES dbc_parse_test.cpp signal_codec_test.cpp raptor_interface_test.cpp transport_test.cpp candump_log_test.cpp alloc_counter.cpp
  DEPS chicane_actuation chicane_models)
