#!/usr/bin/env bash
# Style gate: clang-format (.clang-format) on every tracked C++ file; with --tidy also clang-tidy (.clang-tidy) at zero
# warnings on the module and app sources, from a configured build's compile_commands.json (default build/release).
# clang-tidy takes about 12 CPU seconds per source file here (~80 files: ~10 min on 2 cores); .ci/run runs the format
# check first and tidy after the release build:  scripts/check-style.sh --tidy [BUILD_DIR] [FILE...]
set -euo pipefail
cd "$(dirname "$0")/.."

# Tracked files that exist (a file deleted in the work tree but not yet in git is skipped).
existing() { while read -r f; do [[ -f "$f" ]] && echo "$f"; done; }
mapfile -t cxx_files < <(git ls-files '*.cpp' '*.hpp' '*.h' | existing)
clang-format --dry-run -Werror "${cxx_files[@]}"
echo "clang-format: ${#cxx_files[@]} files clean"

[[ "${1:-}" == "--tidy" ]] || exit 0
shift
build_dir=${1:-build/release}
[[ $# -gt 0 ]] && shift
if [[ ! -f "$build_dir/compile_commands.json" ]]; then
  echo "check-style: $build_dir/compile_commands.json not found (configure that build first)" >&2
  exit 2
fi
if [[ $# -gt 0 ]]; then
  tidy_files=("$@")
else
  mapfile -t tidy_files < <(git ls-files '*/src/*.cpp' 'apps/*.cpp' | grep -v '^tests/fixtures/' | existing)
fi
# Sources that include LibTorch's headers are left out: clang cannot compile LibTorch 1.13's headers with GCC 12's
# libstdc++ (c10::IValue is an incomplete type in ivalue_inl.h: a dozen clang-diagnostic-errors inside torch), so
# tidy would report torch, not us. GCC builds them with -Wall -Wextra -Wpedantic like everything else.
torch_pattern='#include [<"](torch/|ATen/|actseq/predictor/(action_net|model_files)\.hpp)'
kept=()
for file in "${tidy_files[@]}"; do
  if grep -qE "$torch_pattern" "$file"; then echo "clang-tidy: skipping $file (includes LibTorch)"; else kept+=("$file"); fi
done
tidy_files=("${kept[@]}")
# Any warning fails the gate; each file's output is printed once it is done.
printf '%s\n' "${tidy_files[@]}" |
  xargs -P 2 -I{} clang-tidy -p "$build_dir" --quiet --warnings-as-errors='*' {}
echo "clang-tidy: ${#tidy_files[@]} files clean"
