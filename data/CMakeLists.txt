actseq_module(data
  SOURCES src/track.cpp src/action.cpp src/argoverse_csv.cpp
          src/window.cpp src/sample.cpp src/shard.cpp src/dataset.cpp src/dataset_stats.cpp
  PUBLIC_DEPS actseq::core actseq::map
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
