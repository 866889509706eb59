actseq_test(test_map_graph SOURCES test_geometry.cpp test_lane_graph.cpp test_spatial_index.cpp DEPS actseq::map)
actseq_test(test_map_readers
  SOURCES test_reader_sumo.cpp test_reader_argoverse1.cpp test_reader_argoverse2.cpp test_reader_detect.cpp
          test_map_scale.cpp
  DEPS actseq::map pugixml::pugixml)
# The SUMO reader test generates networks with netgenerate at test time (skipped if SUMO is not installed).
find_program(ACTSEQ_NETGENERATE_PROGRAM netgenerate)
if(NOT ACTSEQ_NETGENERATE_PROGRAM)
  set(ACTSEQ_NETGENERATE_PROGRAM "")
endif()
target_compile_definitions(test_map_readers PRIVATE ACTSEQ_NETGENERATE="${ACTSEQ_NETGENERATE_PROGRAM}")
