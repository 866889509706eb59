# Where the modules meet: labeler checked against SUMO truth, dataset builds, closed-loop replay.
if(NOT TARGET actseq::sim)
  message(STATUS "actseq: pipeline module skipped (needs the SUMO harness, ACTSEQ_WITH_SUMO=ON)")
  return()
endif()
actseq_module(pipeline
  SOURCES src/labeler_check.cpp src/dataset_build.cpp src/dataset_build_argoverse.cpp
          src/dataset_build_sumo.cpp src/argoverse_export.cpp
  PUBLIC_DEPS actseq::labeler actseq::sim actseq::eval actseq::data nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Threads::Threads)
