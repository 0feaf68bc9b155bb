# The Raptor emulator (sim/raptor_emulator.*) against the autonomy side's RaptorInterface, and the
# independent CAN writer thread against the emulator.
chicane_test(sim_raptor_test
  SOURCES raptor_emulator_test.cpp can_writer_test.cpp ${PROJECT_SOURCE_DIR}/tests/actuation/alloc_counter.cpp
  DEPS chicane_raptor_emulator chicane_actuation chicane_models)
