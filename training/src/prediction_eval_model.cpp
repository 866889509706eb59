#include "actseq/training/prediction_eval_model.hpp"

#include "actseq/core/parallel_for.hpp"
#include "actseq/training/train_model.hpp"

namespace actseq::training {

pipeline::PredictionEvalResult run_prediction_eval(
    const pipeline::PredictionEvalRequest& request,
    const std::function<void(std::size_t done, std::size_t total)>& progress) {
  const pipeline::ModelPredictor network = [&](const std::filesystem::path& model, const data::DatasetReader& dataset,
                                               const std::string& split, unsigned threads) {
    return predict_split(model, dataset, split, resolve_thread_count(threads), PredictOptions{}.batch_size, progress);
  };
  return pipeline::run_prediction_eval(request, network);
}

}  // namespace actseq::training
