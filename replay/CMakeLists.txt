# actseq::replay: the closed loop (`actseq replay`): online recording and prediction inside a running SUMO
# simulation, the ego's interface and its gap-opening controller, scoring, report and video.
# No LibTorch: the predictor comes through ReplayOptions::load_model (the command passes predictor::Network::load).
if(NOT TARGET actseq::sim)
  message(STATUS "actseq: replay skipped (needs the SUMO harness, ACTSEQ_WITH_SUMO=ON)")
  return()
endif()
actseq_module(replay
  SOURCES src/replay.cpp src/replay_online.cpp src/replay_scoring.cpp src/replay_report.cpp
          src/ego_controller.cpp src/ego_run.cpp src/ego_metrics.cpp src/oracle_degradation.cpp
          src/replay_predictors.cpp src/open_loop.cpp
  PUBLIC_DEPS actseq::pipeline actseq::sim actseq::predictor actseq::render
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
