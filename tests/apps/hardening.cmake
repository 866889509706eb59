# Issue #13 through the built binary: output/input collisions, failed commands, option ranges, error messages.
actseq_test(test_cli_hardening SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_hardening.cpp DEPS actseq::data LABELS cli)
target_include_directories(test_cli_hardening PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../data)
add_dependencies(test_cli_hardening actseq)
if(TARGET actseq::sim)  # the sim run cases need the SUMO harness
  target_compile_definitions(test_cli_hardening PRIVATE ACTSEQ_TEST_HAVE_SUMO=1)
endif()
