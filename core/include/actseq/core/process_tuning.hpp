// Process-wide run-time settings that make the batch work of train, predict and the replay fast on a small CPU,
// applied once at start-up by every actseq binary and by the benchmarks: no user-set environment is needed.
#pragma once

namespace actseq {

// Keeps freed memory in the process for the next batch (glibc malloc: no mmap for large blocks, no trimming of
// the heap) and lets an idle OpenBLAS worker thread sleep at once instead of spinning. Changes no result: the
// same numbers come out, faster (results/bench_predictor.md, step 11). Safe to call more than once.
void tune_process_for_batches();

}  // namespace actseq
