// actseq: the light command line: links neither libsumo nor LibTorch, hands the heavy commands over.
#include "handover.hpp"
#include "runner.hpp"

ACTSEQ_BINARY_SIGNATURE("actseq");

int main(int argc, char** argv) { return actseq::cli::run_main(actseq::cli::Binary::light, argc, argv); }
