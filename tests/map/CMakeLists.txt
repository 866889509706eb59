actseq_test(test_map_graph SOURCES test_geometry.cpp test_lane_graph.cpp test_spatial_index.cpp DEPS actseq::map)
