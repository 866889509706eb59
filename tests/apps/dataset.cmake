# actseq dataset stats | dataset check, run through the built binary; shares the dataset builders of tests/data.
actseq_test(test_cli_dataset SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_dataset.cpp DEPS actseq::data LABELS cli)
target_include_directories(test_cli_dataset PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../data)
add_dependencies(test_cli_dataset actseq)
