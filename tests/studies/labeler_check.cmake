# Labeler check against SUMO truth (runs the actseq CLI, which starts SUMO in child processes).
actseq_test(test_studies_labeler_check SOURCES test_labeler_check.cpp DEPS actseq::studies LABELS sumo)
target_compile_definitions(test_studies_labeler_check PRIVATE ACTSEQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_studies_labeler_check actseq)
