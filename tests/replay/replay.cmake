# actseq replay with a network (LibTorch; the replay itself needs none): the online loop on the FakeSimulator with a
# tiny random network (causality, skipped short histories, the ego's hook, scoring), and the whole command in SUMO
# (labelled sumo).
if(NOT TARGET actseq::predictor_torch)
  return()
endif()
actseq_test(test_replay SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_replay.cpp
            DEPS actseq::replay actseq::predictor_torch fmt::fmt nlohmann_json::nlohmann_json)
actseq_test(test_replay_sumo SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_replay_sumo.cpp
            DEPS actseq::replay actseq::predictor_torch nlohmann_json::nlohmann_json LABELS sumo)
target_compile_definitions(test_replay_sumo PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# Through the light actseq: usage errors of replay as one line (needs the binaries: built with the test).
actseq_test(test_cli_replay SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_replay.cpp LABELS cli)
target_include_directories(test_cli_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)  # cli_runner.hpp
target_compile_definitions(test_cli_replay PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
                                                   ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli_replay actseq)
