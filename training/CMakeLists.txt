# actseq::training: training runs of the network and predictions over a dataset (`actseq train`, `actseq predict`,
# `actseq eval --model`) and the calibration of a trained one (`actseq calibrate`); LibTorch through actseq::predictor_torch.
if(NOT TARGET actseq::predictor_torch)
  message(STATUS "actseq: training skipped (needs LibTorch, ACTSEQ_WITH_TORCH=ON)")
  return()
endif()
actseq_module(training
  SOURCES src/train_model.cpp src/prediction_eval_model.cpp src/calibrate_model.cpp src/data_parallel.cpp
  PUBLIC_DEPS actseq::pipeline actseq::predictor_torch actseq::data
  PRIVATE_DEPS actseq::render fmt::fmt nlohmann_json::nlohmann_json)
