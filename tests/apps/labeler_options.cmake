# --config / --set of label, sim check-labeler and dataset build, run through the built binary (no simulation runs).
actseq_test(test_cli_labeler_options SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_labeler_options.cpp LABELS cli)
target_compile_definitions(test_cli_labeler_options PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(test_cli_labeler_options actseq)
