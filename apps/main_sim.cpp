// actseq-sim: the SUMO commands (sim ..., dataset build --sumo), handed over by actseq.
#include "handover.hpp"
#include "runner.hpp"

ACTSEQ_BINARY_SIGNATURE("actseq-sim");

int main(int argc, char** argv) { return actseq::cli::run_main(actseq::cli::Binary::sim, argc, argv); }
