# actseq baseline | eval through the built binary, on a tiny dataset built in the test.
actseq_test(test_cli_eval SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_eval.cpp DEPS actseq::data nlohmann_json::nlohmann_json
            LABELS cli)
add_dependencies(test_cli_eval actseq)
if(TARGET actseq-torch)  # eval --model runs there (the light actseq hands it over)
  target_compile_definitions(test_cli_eval PRIVATE ACTSEQ_TEST_TORCH_BINARY="$<TARGET_FILE:actseq-torch>")
endif()
