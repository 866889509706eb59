# actseq label, run through the built binary on a map and tracks the test writes (labeler fixtures' roads).
actseq_test(test_cli_label SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_label.cpp
            DEPS actseq::map actseq::data actseq_labeler_fixtures nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_cli_label actseq)
