# actseq::studies: orchestration with SUMO: the labeler checked against SUMO truth, SUMO dataset builds, the
# Argoverse-layout export, their reports.
if(NOT TARGET actseq::sim)
  message(STATUS "actseq: studies skipped (needs the SUMO harness, ACTSEQ_WITH_SUMO=ON)")
  return()
endif()
actseq_module(studies
  SOURCES src/labeler_check.cpp src/dataset_build_sumo.cpp src/sumo_run_plan.cpp src/argoverse_export.cpp
          src/labeler_check_study.cpp src/build_report_sumo.cpp
  PUBLIC_DEPS actseq::pipeline actseq::labeler actseq::sim actseq::eval actseq::data nlohmann_json::nlohmann_json
  PRIVATE_DEPS actseq::render fmt::fmt Threads::Threads)
