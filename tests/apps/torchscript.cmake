# Bring your own predictor (issue #22) through the binaries: actseq's network exported to TorchScript by
# scripts/export_torchscript.py gives the same probabilities in predict, scores in eval --model and runs in replay
# --model. Needs actseq-torch and Debian's python3 with torch (python3-torch); the replay test also actseq-replay.
if(NOT TARGET actseq-torch OR NOT EXISTS /usr/bin/python3)
  return()
endif()
execute_process(COMMAND /usr/bin/python3 -c "import torch" RESULT_VARIABLE actseq_python_has_torch OUTPUT_QUIET
                ERROR_QUIET)
if(NOT actseq_python_has_torch EQUAL 0)
  return()
endif()
actseq_test(test_cli_torchscript SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_torchscript.cpp
            DEPS actseq::data actseq::predictor nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_cli_torchscript actseq actseq-torch)
target_compile_definitions(test_cli_torchscript PRIVATE PYTHON3_EXECUTABLE="/usr/bin/python3"
                                                        ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                        ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
if(TARGET actseq-replay)
  add_dependencies(test_cli_torchscript actseq-replay)
  target_compile_definitions(test_cli_torchscript PRIVATE ACTSEQ_TEST_REPLAY=1)
endif()
