# The Raptor emulator (sim/raptor_emulator.*) against the autonomy side's RaptorInterface, the
# independent CAN writer thread against the emulator, and the paper's freeze in a corner on the
# shared vehicle model (sim::Plant) through the whole CAN path.
chicane_test(sim_raptor_test
  SOURCES raptor_emulator_test.cpp can_writer_test.cpp freeze_in_corner_test.cpp
  DEPS chicane_raptor_emulator chicane_actuation chicane_sim chicane_models chicane_alloc_counter)

# The closed loop of `chicane sim` through the CAN writer (the paper's freeze with and without it),
# its candump log (also through the real `chicane sim` and `chicane can decode` when the app is
# built), and the controller latency option.
chicane_test(sim_closed_loop_test
  SOURCES closed_loop_can_test.cpp closed_loop_latency_test.cpp
  DEPS chicane_closed_loop chicane_actuation)
if(TARGET chicane)
  add_dependencies(sim_closed_loop_test chicane)
  target_compile_definitions(sim_closed_loop_test PRIVATE CHICANE_EXE="$<TARGET_FILE:chicane>")
endif()
