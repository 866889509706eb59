# SUMO dataset builds and the Argoverse-layout export (the fixtures library is tests/pipeline's).
actseq_test(test_argoverse_export SOURCES test_argoverse_export.cpp DEPS actseq::studies)
actseq_test(test_sumo_run_plan SOURCES test_sumo_run_plan.cpp DEPS actseq::studies)
actseq_test(test_dataset_build_sumo SOURCES test_dataset_build_sumo.cpp
            DEPS actseq::studies actseq_dataset_build_fixtures LABELS sumo)
target_include_directories(test_dataset_build_sumo PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)  # cli_runner.hpp
target_compile_definitions(test_dataset_build_sumo PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(test_dataset_build_sumo actseq)  # it runs the CLI binary
# The same build split as a Slurm array runs it (--unit per task, then --merge), without Slurm.
actseq_test(test_dataset_build_array SOURCES test_dataset_build_array.cpp
            DEPS actseq::studies actseq_dataset_build_fixtures LABELS sumo)
target_include_directories(test_dataset_build_array PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)  # cli_runner.hpp
target_compile_definitions(test_dataset_build_array PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(test_dataset_build_array actseq)  # it runs the CLI binary
# scripts/slurm/selftest.sh: a single-node Slurm started and stopped around that array build, compared with the local
# build byte for byte (about 30 s); skipped (77) without Debian's slurm-wlm and munge (scripts/slurm/install-slurm.sh).
# Not in the sanitizer build: it tests the Slurm plumbing, and test_dataset_build_array runs the same code there.
if(NOT ACTSEQ_SANITIZE)
  add_test(NAME test_slurm_selftest COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm/selftest.sh
                                            --actseq $<TARGET_FILE:actseq>)
  set_tests_properties(test_slurm_selftest PROPERTIES LABELS "sumo;slurm" SKIP_RETURN_CODE 77 TIMEOUT 300
                                                      ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
endif()
