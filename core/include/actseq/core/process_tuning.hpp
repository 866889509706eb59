// Process-wide run-time settings that make the batch work of train, predict and the replay fast on a small CPU,
// applied once at start-up by every actseq binary and by the benchmarks: no user-set environment is needed.
#pragma once

#include <optional>
#include <string>

namespace actseq {

// Keeps freed memory in the process for the next batch (glibc malloc: no mmap for large blocks, no trimming of
// the heap) and lets an idle OpenBLAS worker thread sleep at once instead of spinning. Changes no result: the
// same numbers come out, faster (results/bench_predictor.md, step 11). Safe to call more than once.
void tune_process_for_batches();

// Under an address-space limit (ulimit -v), whether the process has room for OpenBLAS's buffers (one of 128 MiB per
// OpenBLAS thread and one for the caller) and the batch work beside them: OpenBLAS does not fail when it cannot map
// a buffer, it retries forever. The message (for exit 8) when the room is missing, nothing when it is there, when no
// limit is set or when OpenBLAS is not loaded (the light actseq). Reserves and releases the room, so it costs no
// memory; run at start-up, before any BLAS call.
std::optional<std::string> blas_address_space_shortfall();

}  // namespace actseq
