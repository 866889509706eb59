# The command table (apps/command_table.cpp) against the built binaries: who lists and who runs each command.
actseq_test(test_cli_commands SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_commands.cpp DEPS actseq_cli_runner LABELS cli)
add_dependencies(test_cli_commands actseq)
