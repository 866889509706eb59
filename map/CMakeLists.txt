actseq_module(map
  SOURCES src/geometry.cpp src/lane_graph.cpp src/spatial_index.cpp
          src/reader_sumo.cpp src/reader_argoverse1.cpp src/reader_argoverse2.cpp src/writer_argoverse1.cpp src/read_map.cpp
          src/map_summary.cpp
  PUBLIC_DEPS actseq::core Eigen3::Eigen
  PRIVATE_DEPS pugixml::pugixml nlohmann_json::nlohmann_json fmt::fmt)
