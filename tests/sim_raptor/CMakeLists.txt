# The Raptor emulator (sim/raptor_emulator.*) against the autonomy side's RaptorInterface, the
# independent CAN writer thread against the emulator, and the paper's freeze in a corner on the
# shared vehicle model (sim::Plant) through the whole CAN path.
chicane_test(sim_raptor_test
  SOURCES raptor_emulator_test.cpp can_writer_test.cpp freeze_in_corner_test.cpp
  DEPS chicane_raptor_emulator chicane_actuation chicane_sim chicane_models chicane_alloc_counter)
