# actseq::pipeline: orchestration without SUMO or LibTorch: labelling a recording, label plots, dataset builds from
# Argoverse files and from track CSV files and the build code every dataset build shares, build reports, prediction
# evaluation (eval, baselines).
find_package(TBB REQUIRED)  # label_recording's streaming pipeline
actseq_module(pipeline
  SOURCES src/dataset_build.cpp src/dataset_build_argoverse.cpp src/dataset_build_tracks.cpp src/label_recording.cpp
          src/label_plots.cpp src/build_report.cpp src/prediction_eval.cpp src/sample_raster.cpp
  PUBLIC_DEPS actseq::labeler actseq::data actseq::eval actseq::predictor nlohmann_json::nlohmann_json
  PRIVATE_DEPS actseq::render fmt::fmt Threads::Threads TBB::tbb)
