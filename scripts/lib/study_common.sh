# Shared by the study scripts (sourced, not run): the cache checks and run records that make them resumable, and the
# build of the release actseq the numbers come from. The caller sets `actseq` (the binary) and `commit`.

# build_actseq LOG: builds (or checks) the release actseq of this commit, unless ACTSEQ names a binary to use.
build_actseq() {
  [ -z "${ACTSEQ:-}" ] || return 0
  { [ -f build/release/build.ninja ] || cmake --preset release; cmake --build --preset release --target actseq; } \
    > "$1" 2>&1 || { tail -30 "$1" >&2; echo "actseq did not build ($1)" >&2; exit 1; }
}

# up_to_date OUTPUT RECORD INPUTS...: OUTPUT exists, is newer than every input and RECORD says it came from them.
up_to_date() {
  local output=$1 record=$2; shift 2
  [ -f "$output" ] && [ -f "$record" ] || return 1
  [ "$(sed -n 's/^inputs=//p' "$record")" = "$*" ] || return 1
  local input
  for input; do [ "$output" -nt "$input" ] || return 1; done
}

# run_recorded RECORD INPUTS -- COMMAND...: runs COMMAND and writes RECORD (inputs, command, seconds, load at the
# start, commit, when actseq was built, finish time) as key=value lines for the report.
run_recorded() {
  local record=$1 inputs=$2; shift 3
  local load start end
  load=$(uptime | sed 's/.*load average: //')
  start=$(date +%s.%N)
  "$@"
  end=$(date +%s.%N)
  {
    echo "inputs=$inputs"
    echo "command=$*"
    echo "seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')"
    echo "load=$load"
    echo "commit=$commit"
    echo "binary_built=$(date -u -r "$actseq" '+%Y-%m-%d %H:%M UTC')"
    echo "finished=$(date -u '+%Y-%m-%d %H:%M UTC')"
  } > "$record.tmp"
  mv "$record.tmp" "$record"
}
