include(GoogleTest)

add_library(actseq_test_support STATIC support/src/map_builders.cpp)
target_include_directories(actseq_test_support PUBLIC support/include)
target_link_libraries(actseq_test_support PUBLIC actseq::map actseq::data PRIVATE actseq_build_options)
target_compile_definitions(actseq_test_support PUBLIC TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
                                                      ACTSEQ_BINARY="$<TARGET_FILE:actseq>")

# One folder per module: tests/<module>/test_<unit>.cpp.
foreach(module core map data render labeler eval sim predictor pipeline training studies replay apps python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The layout's rules on the source tree (scripts/check-layers.py: includes point down, core without OpenCV/libpng,
# eval draws nothing, LibTorch only in predictor_torch, no build switch in a command file), and the same checker on
# a fixture tree with one breach of each rule, whose report it must print exactly.
find_program(ACTSEQ_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME test_layout_rules COMMAND ${ACTSEQ_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check-layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME test_layout_rules_find_breaches
         COMMAND sh -c "! '${ACTSEQ_PYTHON3}' '${PROJECT_SOURCE_DIR}/scripts/check-layers.py' '${CMAKE_CURRENT_SOURCE_DIR}/fixtures/layout_breaches' > '${CMAKE_CURRENT_BINARY_DIR}/layout_breaches.txt' && diff '${CMAKE_CURRENT_BINARY_DIR}/layout_breaches.txt' '${CMAKE_CURRENT_SOURCE_DIR}/fixtures/layout_breaches/expected.txt'")
set_tests_properties(test_layout_rules test_layout_rules_find_breaches PROPERTIES LABELS unit)
