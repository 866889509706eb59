add_library(actseq_labeler_fixtures STATIC labeler_fixtures.cpp)
target_link_libraries(actseq_labeler_fixtures PUBLIC actseq::map actseq::data PRIVATE actseq::core actseq_build_options)
target_include_directories(actseq_labeler_fixtures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

actseq_test(test_labeler_units
  SOURCES test_params.cpp test_smoother.cpp test_lateral_fit.cpp test_lane_assignment.cpp test_lane_models.cpp
  DEPS actseq::labeler actseq_labeler_fixtures)
actseq_test(test_labeler_scenarios
  SOURCES test_labeler_scenarios.cpp test_partial_changes.cpp test_turn_evidence.cpp test_turn_edges.cpp
    test_standing_evidence.cpp
  DEPS actseq::labeler actseq_labeler_fixtures)
actseq_test(test_labeler_connected_paths
  SOURCES test_connected_paths.cpp
  DEPS actseq::labeler actseq_labeler_fixtures)
actseq_test(test_labeler_map_cut
  SOURCES test_map_cut.cpp
  DEPS actseq::labeler actseq_labeler_fixtures)
