#include "actseq/training/prediction_eval_model.hpp"

#include <variant>

#include "actseq/core/parallel_for.hpp"
#include "actseq/training/train_model.hpp"

namespace actseq::training {

pipeline::PredictionEvalResult run_prediction_eval(
    const pipeline::PredictionEvalRequest& request,
    const std::function<void(std::size_t done, std::size_t total)>& progress,
    const std::function<void(const std::string& line)>& notice) {
  const auto* model_source = std::get_if<pipeline::TrainedModel>(&request.source);
  const predictor::CalibrationUse calibration = model_source == nullptr || model_source->calibrated
                                                    ? predictor::CalibrationUse::apply
                                                    : predictor::CalibrationUse::off;
  const pipeline::ModelPredictor network = [&](const std::filesystem::path& model, const data::DatasetReader& dataset,
                                               const std::string& split, unsigned threads) {
    return predict_split(model, dataset, split, resolve_thread_count(threads), PredictOptions{}.batch_size, progress,
                         calibration, notice);
  };
  return pipeline::run_prediction_eval(request, network);
}

}  // namespace actseq::training
