# SUMO dataset builds and the Argoverse-layout export (the fixtures library is tests/pipeline's).
actseq_test(test_argoverse_export SOURCES test_argoverse_export.cpp DEPS actseq::studies)
actseq_test(test_sumo_run_plan SOURCES test_sumo_run_plan.cpp DEPS actseq::studies)
actseq_test(test_dataset_build_sumo SOURCES test_dataset_build_sumo.cpp
            DEPS actseq::studies actseq_dataset_build_fixtures LABELS sumo)
target_include_directories(test_dataset_build_sumo PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)  # cli_runner.hpp
target_compile_definitions(test_dataset_build_sumo PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(test_dataset_build_sumo actseq)  # it runs the CLI binary
