#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of every test that does not need LibTorch.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
# libsumo is not instrumented: its allocations at exit are not ours (see tests/lsan.supp).
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cmake --preset debug-asan
cmake --build --preset debug-asan -j "$(nproc)"
ctest --preset debug-asan
