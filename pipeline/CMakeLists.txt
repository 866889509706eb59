# Where the modules meet, in two targets.
# actseq::pipeline needs no SUMO: dataset builds from Argoverse files and the build code every dataset build shares,
# labeling of recordings, label plots, build reports, prediction evaluation (eval, baselines).
find_package(TBB REQUIRED)  # label_recording's streaming pipeline
actseq_module(pipeline
  SOURCES src/dataset_build.cpp src/dataset_build_argoverse.cpp src/label_recording.cpp src/label_plots.cpp
          src/build_report.cpp src/prediction_eval.cpp src/ego_metrics.cpp
  PUBLIC_DEPS actseq::labeler actseq::data actseq::eval actseq::predictor nlohmann_json::nlohmann_json
  PRIVATE_DEPS actseq::render fmt::fmt Threads::Threads TBB::tbb)

# actseq::pipeline_torch trains and runs the network (LibTorch): `actseq train`, `actseq predict`.
if(TARGET actseq::predictor_torch)
  actseq_module(pipeline_torch
    SOURCES src/train_model.cpp
    PUBLIC_DEPS actseq::pipeline actseq::predictor_torch actseq::eval actseq::data
    PRIVATE_DEPS actseq::render fmt::fmt nlohmann_json::nlohmann_json)
endif()

# actseq::pipeline_sim runs SUMO: the labeler checked against SUMO truth, SUMO dataset builds, the Argoverse-layout
# export (and, later, closed-loop replay). Its headers share pipeline/include; they need the sim module.
if(NOT TARGET actseq::sim)
  message(STATUS "actseq: pipeline_sim skipped (needs the SUMO harness, ACTSEQ_WITH_SUMO=ON)")
  return()
endif()
actseq_module(pipeline_sim
  SOURCES src/labeler_check.cpp src/dataset_build_sumo.cpp src/sumo_run_plan.cpp src/argoverse_export.cpp
          src/labeler_check_study.cpp src/build_report_sumo.cpp
          src/ego_controller.cpp src/ego_run.cpp
  PUBLIC_DEPS actseq::pipeline actseq::labeler actseq::sim actseq::eval actseq::data nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Threads::Threads)

# actseq::pipeline_replay: `actseq replay`, online predictions inside a running SUMO simulation (needs both SUMO and
# LibTorch; replay_model.cpp is its only source that includes LibTorch).
if(TARGET actseq::pipeline_torch)
  actseq_module(pipeline_replay
    SOURCES src/replay.cpp src/replay_online.cpp src/replay_scoring.cpp src/replay_report.cpp src/replay_model.cpp
    PUBLIC_DEPS actseq::pipeline_sim actseq::pipeline_torch actseq::render
    PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
endif()
