# The replay ego: metrics, the gap-opening controller on pure-logic fixtures and the FakeSimulator, and a
# scripted cut-in in real SUMO (labelled sumo: libsumo is a process-wide singleton, one test per process).
actseq_test(test_replay_ego_metrics SOURCES test_ego_metrics.cpp DEPS actseq::replay)
actseq_test(test_replay_ego_controller SOURCES test_ego_controller.cpp DEPS actseq::replay)
actseq_test(test_replay_ego_sumo SOURCES test_ego_sumo.cpp DEPS actseq::replay actseq::map LABELS sumo)
target_compile_definitions(test_replay_ego_sumo PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# --ego-policy through the light actseq (needs the actseq-replay binary, which loads the network: LibTorch).
if(TARGET actseq::predictor_torch)
  actseq_test(test_cli_ego SOURCES test_cli_ego.cpp DEPS nlohmann_json::nlohmann_json LABELS sumo cli)
  target_include_directories(test_cli_ego PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)  # cli_runner.hpp
  target_compile_definitions(test_cli_ego PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
                                                  ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_cli_ego actseq)
endif()
# scripts/closed_loop_check.py (issue #21's paired comparison) on hand-made ego.json files; Debian's python3 (scipy).
if(EXISTS /usr/bin/python3)
  add_test(NAME test_closed_loop_check COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_closed_loop_check.py)
  set_tests_properties(test_closed_loop_check PROPERTIES ENVIRONMENT "ACTSEQ_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                                         LABELS python SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
