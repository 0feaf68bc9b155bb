chicane_test(actuation_test
  SOURCES dbc_parse_test.cpp signal_codec_test.cpp
  DEPS chicane_actuation)
