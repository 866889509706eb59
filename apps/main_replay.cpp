// actseq-replay: replay, with SUMO and LibTorch in one process, handed over by actseq.
#include "actseq/predictor/torch_errors.hpp"
#include "handover.hpp"
#include "runner.hpp"

ACTSEQ_BINARY_SIGNATURE("actseq-replay");

int main(int argc, char** argv) {
  return actseq::cli::run_main(actseq::cli::Binary::replay, argc, argv, actseq::predictor::torch_error_message);
}
