include(GoogleTest)

add_library(actseq_test_support STATIC support/src/map_builders.cpp)
target_include_directories(actseq_test_support PUBLIC support/include)
target_link_libraries(actseq_test_support PUBLIC actseq::map actseq::data PRIVATE actseq_build_options)
target_compile_definitions(actseq_test_support PUBLIC TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
                                                      ACTSEQ_BINARY="$<TARGET_FILE:actseq>")

# One folder per module: tests/<module>/test_<unit>.cpp.
foreach(module core map data render labeler eval sim predictor pipeline training studies replay apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
