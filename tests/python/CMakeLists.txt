# The Python module's tests (python/): unittest scripts run by Debian's Python with the built module on PYTHONPATH,
# against the built `actseq` binary and tiny fixtures; registered only where the module is built. Not in sanitizer
# builds: an instrumented extension needs its sanitizer runtime preloaded into an uninstrumented interpreter.
if(NOT TARGET actseq_python OR ACTSEQ_SANITIZE)
  return()
endif()
# One sample's raster as the C++ rasterizer draws it (the byte comparison with actseq.Dataset), and a dataset copy
# with simulator truth labels (SUMO datasets have them; building one would need SUMO).
add_executable(python_test_helper test_helper.cpp)
target_link_libraries(python_test_helper PRIVATE actseq::predictor actseq::data actseq_build_options)

set(python_test_environment
    "PYTHONPATH=$<TARGET_FILE_DIR:actseq_python>"
    "ACTSEQ_BINARY=$<TARGET_FILE:actseq>"
    "ACTSEQ_TEST_HELPER=$<TARGET_FILE:python_test_helper>"
    "ACTSEQ_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "OMP_WAIT_POLICY=PASSIVE"
    "OMP_NUM_THREADS=1")
foreach(script module label metrics dataset dataloader)
  add_test(NAME test_python_${script} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_${script}.py)
  # 77: the script's way of saying "skipped" (the DataLoader test without torch).
  set_tests_properties(test_python_${script} PROPERTIES ENVIRONMENT "${python_test_environment}" LABELS python
                                                        SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()
add_custom_target(python_test_deps DEPENDS actseq_python actseq python_test_helper)
