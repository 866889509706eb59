// actseq-torch: the LibTorch commands (train, predict, eval --model), handed over by actseq.
#include "actseq/predictor/torch_errors.hpp"
#include "handover.hpp"
#include "runner.hpp"

ACTSEQ_BINARY_SIGNATURE("actseq-torch");

int main(int argc, char** argv) {
  return actseq::cli::run_main(actseq::cli::Binary::torch, argc, argv, actseq::predictor::torch_error_message);
}
