// `actseq eval --model`: pipeline's prediction evaluation with a trained network as the source of predictions (the
// one part of eval that needs LibTorch, which pipeline does not link).
#pragma once

#include <cstddef>
#include <functional>

#include "actseq/pipeline/prediction_eval.hpp"

namespace actseq::training {

// pipeline::run_prediction_eval(request) where a TrainedModel source predicts the split with the network
// (predict_split, its default batch size); the other sources are run as pipeline runs them. `progress`: samples
// predicted so far, of all.
pipeline::PredictionEvalResult run_prediction_eval(
    const pipeline::PredictionEvalRequest& request,
    const std::function<void(std::size_t done, std::size_t total)>& progress = {});

}  // namespace actseq::training
