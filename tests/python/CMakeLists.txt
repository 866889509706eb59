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

# cmake --install of this build into a temporary prefix, the module imported from there (test_install.py); not
# with an absolute ACTSEQ_PYTHON_INSTALL_DIR, which the test would write outside its prefix.
if(NOT IS_ABSOLUTE "${ACTSEQ_PYTHON_INSTALL_DIR}")
  add_test(NAME test_python_install COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py)
  set_tests_properties(
    test_python_install
    PROPERTIES ENVIRONMENT "ACTSEQ_SOURCE_DIR=${PROJECT_SOURCE_DIR};ACTSEQ_BUILD_DIR=${PROJECT_BINARY_DIR};\
CMAKE_COMMAND=${CMAKE_COMMAND};ACTSEQ_PYTHON_INSTALL_DIR=${ACTSEQ_PYTHON_INSTALL_DIR}"
               LABELS python TIMEOUT 120)
endif()

# examples/python's walk-through at its tiny size (about 40 s): SUMO builds the dataset and runs the replay, Python's
# torch trains the model, LibTorch scores it. Registered only where all three are.
if(TARGET actseq-sim AND TARGET actseq-replay AND TARGET actseq-torch)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import torch" RESULT_VARIABLE actseq_python_torch_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(actseq_python_torch_missing EQUAL 0)
    add_test(NAME test_python_example COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_example.py)
    set_tests_properties(test_python_example PROPERTIES ENVIRONMENT
                         "${python_test_environment};SUMO_HOME=${ACTSEQ_SUMO_HOME}" LABELS python TIMEOUT 300)
    add_dependencies(python_test_deps actseq-sim actseq-replay actseq-torch)
  endif()
endif()
