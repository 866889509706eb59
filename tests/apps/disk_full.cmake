# #24 class 6: a full disk and a read-only file system named in every command's error (small tmpfs mounts; skipped
# without root).
actseq_test(test_cli_disk_full SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_disk_full.cpp LABELS cli)
target_compile_definitions(test_cli_disk_full PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                      ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(test_cli_disk_full actseq)
if(TARGET actseq::sim)
  target_compile_definitions(test_cli_disk_full PRIVATE ACTSEQ_TEST_HAVE_SUMO=1)
endif()
if(TARGET actseq-torch)
  target_compile_definitions(test_cli_disk_full PRIVATE ACTSEQ_TEST_HAVE_TORCH=1)
endif()
