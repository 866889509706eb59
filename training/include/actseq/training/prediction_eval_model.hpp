// `actseq eval --model`: pipeline's prediction evaluation with a trained network as the source of predictions (the
// one part of eval that needs LibTorch, which pipeline does not link).
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "actseq/pipeline/prediction_eval.hpp"

namespace actseq::training {

// pipeline::run_prediction_eval(request) where a TrainedModel source predicts the split with the network
// (predict_split, its default batch size; its calibration unless TrainedModel::calibrated is false); the other
// sources are run as pipeline runs them. `progress`: samples predicted so far, of all; `notice`: the line saying the
// model has no calibration to apply.
pipeline::PredictionEvalResult run_prediction_eval(
    const pipeline::PredictionEvalRequest& request,
    const std::function<void(std::size_t done, std::size_t total)>& progress = {},
    const std::function<void(const std::string& line)>& notice = {});

}  // namespace actseq::training
