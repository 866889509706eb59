actseq_module(map
  SOURCES src/geometry.cpp src/lane_graph.cpp src/spatial_index.cpp
  PUBLIC_DEPS actseq::core Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
