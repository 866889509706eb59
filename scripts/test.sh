#!/usr/bin/env bash
# Builds the release preset and runs the whole test suite (what README's second command and CI run).
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cmake --preset release
cmake --build --preset release -j "$(nproc)"
ctest --preset release
