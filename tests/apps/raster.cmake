# actseq raster, run through the built binary; builds its datasets with the predictor tests' helpers.
actseq_test(test_cli_raster SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_raster.cpp DEPS actseq::data actseq::map LABELS cli)
target_include_directories(test_cli_raster PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../predictor)
add_dependencies(test_cli_raster actseq)
target_compile_definitions(test_cli_raster PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # configs/ablation
