# The light actseq hands sim/train/predict/eval --model over to actseq-sim / actseq-torch (apps/handover.cpp);
# runs the binaries.
actseq_test(test_cli_handover SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_handover.cpp LABELS cli)
add_dependencies(test_cli_handover actseq)
if(TARGET actseq-sim)
  target_compile_definitions(test_cli_handover PRIVATE ACTSEQ_TEST_SIM_BINARY="$<TARGET_FILE:actseq-sim>")
endif()
if(TARGET actseq-torch)
  target_compile_definitions(test_cli_handover PRIVATE ACTSEQ_TEST_TORCH_BINARY="$<TARGET_FILE:actseq-torch>")
endif()
