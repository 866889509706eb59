#!/usr/bin/env bash
# Step 10 (issue #19) byte-identity check: runs one set of commands with the binaries of one build and keeps every
# output, its stdout/stderr and exit code, so two builds can be compared file by file (compare.sh).
#
#   bash results/step10_identity/make.sh BIN_DIR OUT     # BIN_DIR holds actseq, actseq-sim, actseq-torch, actseq-replay
#
# Covered: --help of every command, the demo's commands (sim run, map info/render, tracks info, label, check-labeler,
# a SUMO dataset build and its Table I, raster, predict, eval of predictions / k-NN / map heuristic / --model),
# an Argoverse-layout export and build, a training of the tests' tiny config (3 epochs) and its resume, a short
# replay with video and with the prediction ego, and a set of bad inputs (message and exit code).
set -uo pipefail
O=$2
# Each build's binaries run from one path, so that `--help`'s "Usage: PATH ..." line is the same for both.
B=/tmp/actseq-identity-bin
rm -rf "$B" && mkdir -p "$B" && cp "$1"/actseq "$1"/actseq-sim "$1"/actseq-torch "$1"/actseq-replay "$B"/
M=$(cd "$(dirname "$0")/../.." && pwd)
export SUMO_HOME=/usr/share/sumo OMP_WAIT_POLICY=PASSIVE
rm -rf "$O" && mkdir -p "$O/runs"
A="$B/actseq"
n=0
# run NAME ARGS...: one command of actseq, its stdout, stderr and exit code kept under runs/NAME.*
run() {
  local name=$1; shift
  n=$((n + 1))
  (cd "$O" && "$A" "$@" > "runs/$name.out" 2> "runs/$name.err"; echo $? > "runs/$name.rc")
  printf '%3d %-28s exit %s\n' "$n" "$name" "$(cat "$O/runs/$name.rc")"
}
# Every command's --help (the order of `actseq --help` included).
run help --help
for c in "map info" "map render" "tracks info" "label" "sim" "sim run" "sim check-labeler" "sim export-argoverse" \
         "dataset" "dataset build" "dataset stats" "dataset check" "train" "predict" "raster" "baseline" "eval" "replay"; do
  # shellcheck disable=SC2086
  run "help_${c// /_}" $c --help
done
run version --version

# The demo's commands (scripts/demo.sh), shorter.
S=$M/scenarios
run sim_run sim run --scenario "$S/grid_town.json" --seed 1 --duration 60 --out sim
run map_info map info sim/map.net.xml
run map_info_json map info sim/map.net.xml --json
run map_render map render sim/map.net.xml --out map.png
run tracks_info tracks info sim/tracks.csv
run label label --map sim/map.net.xml --tracks sim/tracks.csv --agents all --summary summary.jsonl --out labels.csv \
  --plot label_plots
run check_labeler sim check-labeler --scenario "$S/intersection4.json" --seeds 1,2 --duration 60 --noise 0,0.3 --out check
run ds_build dataset build --sumo --scenario "$S/intersection4.json" --samples 600 --duration 60 --split 2,1,1 \
  --seed 1001 --quiet --out dataset
run ds_stats dataset stats dataset
run export sim export-argoverse --scenario "$S/arterial.json" --seeds 3 --val-seeds 4 --duration 40 --out export
run ds_av dataset build --argoverse export --maps export/map_files --quiet --out dataset_av
run ds_av_stats dataset stats dataset_av
run raster raster --data dataset --split test --sample 0 --out raster0.png
run predict predict --model "$M/results/models/cpu" --data dataset --split test --out preds.bin
run eval_preds eval --data dataset --split test --predictions preds.bin --out eval_preds
run eval_sumo eval --data dataset --split test --predictions preds.bin --truth sumo --out eval_sumo
run eval_knn eval --data dataset --split test --baseline knn --k 9 --train dataset --out eval_knn
run eval_map eval --data dataset --split test --baseline map --out eval_map
run baseline baseline --baseline random --train dataset --data dataset --split test --out random.bin
run eval_model eval --data dataset --split test --model "$M/results/models/cpu" --out eval_model

# A training of the tests' tiny config, killed-free: 2 epochs, then --resume to 3.
cat > "$O/tiny.json" <<'JSON'
{
  "name": "tiny",
  "raster": {"resolution_px": 16, "extent_m": 50},
  "layers": [{"type": "conv2d", "channels": 4, "kernel": 3, "stride": 2},
             {"type": "conv3d", "channels": 4, "kernel": 3, "kernel_t": 3},
             {"type": "maxpool2d"},
             {"type": "conv3d", "channels": 8, "kernel": 3, "kernel_t": 3}],
  "hidden": [16],
  "training": {"batch_size": 16, "epochs": 3, "epoch_samples": 256}
}
JSON
run train train --data dataset --config tiny.json --out tiny_model --seed 3 --epochs 2
run bad_resume_seed train --data dataset --out tiny_model --resume --epochs 3
run train_resume train --data dataset --out tiny_model --resume --epochs 3 --seed 3
run predict_tiny predict --model tiny_model --data dataset --split test --out preds_tiny.bin
run eval_tiny eval --data dataset --split test --model tiny_model --out eval_tiny

# The closed loop: a short replay with its video, and the prediction ego.
run replay replay --scenario "$S/grid_town.json" --model "$M/results/models/cpu" --ego auto --duration 40 --seed 1001 \
  --out replay
run replay_ego replay --scenario "$S/arterial.json" --model "$M/results/models/cpu" --ego auto --duration 40 --seed 2 \
  --no-video --ego-policy prediction --out replay_ego

# Bad input: one line and an exit code each.
printf 'TIMESTAMP,TRACK_ID\n1,2\n' > "$O/bad.csv"
run bad_tracks tracks info bad.csv
run bad_option map info --nope
run bad_model predict --model dataset --data dataset --split test --out x.bin
run bad_eval_sources eval --data dataset --split test --out e
run bad_replay replay --scenario "$S/grid_town.json" --model "$M/results/models/cpu" --radius -1 --out r
run bad_sim sim run --scenario bad.csv --out s
run bad_out_in_input eval --data dataset --split test --predictions preds.bin --out dataset/inner
run bad_train_exists train --data dataset --config tiny.json --out tiny_model
run bad_ds_build dataset build --sumo --scenario "$S/grid_town.json" --samples 0 --out d
echo "done: $n commands into $O"
