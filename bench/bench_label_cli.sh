#!/usr/bin/env bash
# Labeler throughput on ONE big recording, end to end through the CLI (`actseq label --agents all`: read the map and
# the CSV, label, write labels.csv and summary.jsonl), the shape bench_labeler's folder of 5 s windows does not
# cover. The recording is a `sim run` of scenarios/grid_town.json for 900 s (about 70 MB, 1.37 M points, 1,119
# tracks), made once into DATA_DIR. Per thread count: the best wall time of REPEATS runs, points/s, CPU seconds
# (user + system) and peak RSS from /usr/bin/time -v, against the input size.
#
# Usage: bench/bench_label_cli.sh ACTSEQ [DATA_DIR] [REPEATS] [THREADS...]
#        (defaults: DATA_DIR=build/bench_label_cli_data, REPEATS=3, THREADS="1 2")
set -euo pipefail
actseq=$(realpath "${1:?usage: bench/bench_label_cli.sh ACTSEQ [DATA_DIR] [REPEATS] [THREADS...]}")
data=${2:-build/bench_label_cli_data}
repeats=${3:-3}
shift $(($# < 3 ? $# : 3))
threads_list=${*:-1 2}
here=$(cd "$(dirname "$0")/.." && pwd)

run="$data/grid_town_900"
if [[ ! -f "$run/tracks.csv" ]]; then
  mkdir -p "$data"
  echo "making the recording (sim run grid_town --duration 900, a few minutes) into $run" >&2
  "$actseq" sim run --scenario "$here/scenarios/grid_town.json" --duration 900 --out "$run" >"$data/sim_run.log"
fi
tracks="$run/tracks.csv"
map="$run/map.net.xml"
input_bytes=$(stat -c %s "$tracks")
rows=$(($(wc -l <"$tracks") - 1))
out="$data/out"
mkdir -p "$out"

echo "input: $tracks ($input_bytes bytes, $rows rows), map $map"
echo "load before: $(uptime)"
echo
echo "| threads | points | wall s (best of $repeats) | points/s (wall) | CPU s | points per CPU s | speed-up | peak RSS MB | RSS / input |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
one_thread_rate=""
for threads in $threads_list; do
  best_wall="" best_cpu="" best_rss="" points=""
  for ((r = 0; r < repeats; r++)); do
    # A fresh output, as when labelling a new recording: replacing the last run's 79 MB labels.csv would add the file
    # system's 0.03-0.06 s of freeing it to every run, on one thread whatever --threads says.
    rm -f "$out/labels.csv" "$out/summary.jsonl"
    /usr/bin/time -v -o "$out/time.txt" "$actseq" label --map "$map" --tracks "$tracks" --agents all \
      --threads "$threads" --out "$out/labels.csv" --summary "$out/summary.jsonl" >"$out/label.log"
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s}' "$out/time.txt")
    cpu=$(awk -F': ' '/User time/ {u = $2} /System time/ {s = $2} END {print u + s}' "$out/time.txt")
    rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$out/time.txt")
    points=$(sed -n 's/^labelled [0-9]* of [0-9]* tracks\? (\([0-9]*\) steps).*/\1/p' "$out/label.log")
    if [[ -z "$best_wall" ]] || awk -v a="$wall" -v b="$best_wall" 'BEGIN {exit !(a < b)}'; then
      best_wall=$wall best_cpu=$cpu
    fi
    if [[ -z "$best_rss" || "$rss_kb" -gt "$best_rss" ]]; then best_rss=$rss_kb; fi  # the worst peak
  done
  rate=$(awk -v p="$points" -v w="$best_wall" 'BEGIN {printf "%.0f", p / w}')
  [[ -z "$one_thread_rate" ]] && one_thread_rate=$rate
  awk -v t="$threads" -v p="$points" -v w="$best_wall" -v c="$best_cpu" -v rate="$rate" -v one="$one_thread_rate" \
    -v rss="$best_rss" -v in_bytes="$input_bytes" \
    'BEGIN {printf "| %s | %d | %.2f | %d | %.2f | %.0f | %.2fx | %.1f | %.2f |\n", t, p, w, rate, c, p / c, rate / one,
            rss / 1024, rss * 1024 / in_bytes}'
done
echo
echo "load after: $(uptime)"
