// actseq eval in actseq-torch: the same command as the light actseq's, where --model makes the network predict the
// split (training::run_prediction_eval).
#include <memory>

#include "actseq/training/prediction_eval_model.hpp"
#include "commands.hpp"
#include "eval_args.hpp"
#include "predict_progress.hpp"

namespace actseq::cli {

void register_eval_model_command(CLI::App& eval) {
  auto args = std::make_shared<EvalArgs>();
  add_eval_options(eval, *args);
  eval.callback([args] {
    print_eval(training::run_prediction_eval(eval_request(*args), predict_progress_printer(), print_model_note), *args);
  });
}

}  // namespace actseq::cli
