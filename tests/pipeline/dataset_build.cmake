# Dataset builds: unit tests need no SUMO; `sumo`-labelled ones run simulations, `cli` ones run the binary.
add_library(actseq_dataset_build_fixtures STATIC ${CMAKE_CURRENT_LIST_DIR}/dataset_build_fixtures.cpp)
target_include_directories(actseq_dataset_build_fixtures PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(actseq_dataset_build_fixtures PUBLIC actseq::data actseq::map actseq_test_support
                      PRIVATE fmt::fmt actseq_build_options)
actseq_test(test_dataset_build SOURCES test_dataset_build_windows.cpp test_dataset_build_argoverse.cpp
            DEPS actseq::pipeline actseq_dataset_build_fixtures)
# dataset build through the binary: the Argoverse path in every build, --sumo's usage errors as this build has them.
actseq_test(test_cli_dataset_build SOURCES test_cli_dataset_build.cpp LABELS cli)
target_include_directories(test_cli_dataset_build PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)  # cli_runner.hpp
target_compile_definitions(test_cli_dataset_build PRIVATE ACTSEQ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
if(TARGET actseq::studies)
  target_compile_definitions(test_cli_dataset_build PRIVATE ACTSEQ_TEST_HAVE_SUMO=1)
endif()
add_dependencies(test_cli_dataset_build actseq)  # it runs the CLI binary
# dataset build --tracks: track CSV files on the SUMO net and Argoverse 2 fixtures, checked against `actseq label`.
actseq_test(test_dataset_build_tracks SOURCES test_dataset_build_tracks.cpp
            DEPS actseq::pipeline actseq_dataset_build_fixtures actseq_labeler_fixtures)
