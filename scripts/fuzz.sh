#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) and runs each for SECONDS (default 300), seeded with the
# test fixtures. Prints executions and findings per target; crash inputs land in build/fuzz/findings/<target>/.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
#        scripts/fuzz.sh --cli [SECONDS] [SEED] [ACTSEQ_BINARY]: option values of every command instead (issue #13:
#        exit code in the table, one error line, no crash, nothing outside the scratch folder changed; fuzz_cli.py).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--cli" ]; then
  shift
  exec python3 scripts/fuzz_cli.py "$@"
fi
seconds=${1:-300}; shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_sumo_net fuzz_argoverse1_xml fuzz_argoverse2_json fuzz_argoverse_csv \
                                     fuzz_argoverse_csv_pieces fuzz_tensor_archive)
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)" --target "${targets[@]}"
declare -A seeds=([fuzz_sumo_net]="*.net.xml" [fuzz_argoverse1_xml]="*vector_map*.xml" \
                  [fuzz_argoverse2_json]="*.json" [fuzz_argoverse_csv]="*.csv" [fuzz_argoverse_csv_pieces]="*.csv" \
                  [fuzz_tensor_archive]="*.pt")
for t in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$t; findings=build/fuzz/findings/$t
  mkdir -p "$corpus" "$findings"
  find tests/fixtures -name "${seeds[$t]}" -size -200k -exec cp {} "$corpus/" \; 2>/dev/null || true
  log=build/fuzz/$t.log
  set +e
  ASAN_OPTIONS=detect_leaks=1 ./build/fuzz/fuzz/$t "$corpus" -max_total_time="$seconds" -max_len=65536 \
    -artifact_prefix="$findings/" -print_final_stats=1 >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
  crashes=$(find "$findings" -type f | wc -l)
  echo "$t: exit=$rc executions=${execs:-?} findings=$crashes seconds=$seconds corpus=$(ls "$corpus" | wc -l)"
done
