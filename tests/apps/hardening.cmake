# Issue #13 through the built binary: output/input collisions, failed commands, option ranges, error messages.
actseq_test(test_cli_hardening SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_hardening.cpp DEPS actseq::data LABELS cli)
target_include_directories(test_cli_hardening PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../data)
add_dependencies(test_cli_hardening actseq)
