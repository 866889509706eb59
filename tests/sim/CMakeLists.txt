# sim tests. Unit tests need no SUMO; the `sumo`-labelled ones start libsumo, a process-wide singleton:
# gtest_discover_tests registers every TEST as its own ctest entry, i.e. its own process.
# Filter them with `ctest -L sumo` / `ctest -LE sumo`.
if(NOT TARGET actseq::sim)
  return()
endif()
actseq_test(test_sim_unit SOURCES test_ground_truth.cpp test_noise.cpp test_noise_json.cpp test_scenario.cpp test_driver_behaviour.cpp
            test_online_recording.cpp test_layout_generator.cpp DEPS actseq::sim fmt::fmt)
# Child processes and the simulator's control calls (no SUMO: sleeping children, the FakeSimulator).
actseq_test(test_sim_process SOURCES test_child_process.cpp test_simulator_control.cpp DEPS actseq::sim)
# The realistic recording seen through the labeler (no SUMO: recordings built on small maps).
actseq_test(test_sim_labeler SOURCES test_driver_behaviour_labeler.cpp DEPS actseq::sim actseq::labeler fmt::fmt)
actseq_test(test_sim_sumo SOURCES test_libsumo.cpp test_run.cpp test_run_batch.cpp test_layout_run.cpp test_signals.cpp DEPS actseq::sim fmt::fmt nlohmann_json::nlohmann_json
            LABELS sumo)
foreach(t test_sim_unit test_sim_sumo test_sim_labeler)
  target_compile_definitions(${t} PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
endforeach()
# The CLI tests run the actseq binary: build it with the tests.
add_dependencies(test_sim_sumo actseq)
