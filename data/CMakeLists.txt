find_package(TBB REQUIRED)  # the parallel CSV reader
actseq_module(data
  SOURCES src/track.cpp src/action.cpp src/argoverse_csv.cpp
          src/window.cpp src/sample.cpp src/shard.cpp src/dataset_manifest.cpp src/dataset_writer.cpp src/dataset_reader.cpp
          src/dataset_stats.cpp src/tracks_summary.cpp src/signals.cpp
  PUBLIC_DEPS actseq::core
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
