#!/usr/bin/env bash
# Runs every libFuzzer target of a MESHGRASP_FUZZ build for FUZZ_SECONDS each (default 8: about a
# minute in all), seeded from the repository's own files and from small outputs of the main
# build's tool (a dataset, a classifier, bench records). Exits non-zero when a target finds a
# crash, a hang (an input over 30 s) or a leak; the input is kept in FINDINGS (default
# FUZZ_BUILD/fuzz-findings) to become a regression file beside the loader's tests.
#
#   tests/fuzz/run_fuzzers.sh FUZZ_BUILD MAIN_BUILD
#
# FUZZ_RUNS=N runs each target for N executions instead of FUZZ_SECONDS (the by-hand long run:
# FUZZ_RUNS=100000); FUZZ_TARGETS="fuzz_a fuzz_b" runs only those.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fuzz_build="$(cd "$1" && pwd)"
main_build="$(cd "$2" && pwd)"
seconds="${FUZZ_SECONDS:-8}"
findings="${FINDINGS:-$fuzz_build/fuzz-findings}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$findings"
meshgrasp="$main_build/bin/meshgrasp"

# Seeds that need the tool: a small dataset, a classifier trained on it, a few trial records.
"$meshgrasp" datagen --out "$work/data" --scenes 6 --seed 11 > /dev/null 2>&1
"$meshgrasp" train --data "$work/data" --out "$work/classifier.yml" > /dev/null 2>&1
"$meshgrasp" bench --trials-per-object 1 --seed 11 --methods proposed \
  --classifier "$work/classifier.yml" --jsonl "$work/trials.jsonl" > /dev/null 2>&1

seed() {  # seed TARGET FILE...: copies FILEs into TARGET's corpus
  local target="$1"; shift
  mkdir -p "$work/corpus/$target"
  local k=0
  for file in "$@"; do cp "$file" "$work/corpus/$target/seed_$((k++))"; done
}
seed fuzz_mesh_import "$root"/scenes/objects/*.ply "$root"/tests/data/corrupt_meshes/*
seed fuzz_object_annotation "$root"/scenes/objects/*.json
seed fuzz_camera_json "$root"/tests/data/real-rgbd/*/camera.json "$work/data/camera.json"
seed fuzz_frame_images "$root"/tests/data/real-rgbd/*/*.png
seed fuzz_classifier_file "$work/classifier.yml"
scene="$(ls -d "$work"/data/train/* | head -1)"
mkdir -p "$work/corpus/fuzz_bop_scene"
{ cat "$scene/scene_camera.json"; printf '\0'; cat "$scene/scene_gt.json"; } \
  > "$work/corpus/fuzz_bop_scene/seed_0"
seed fuzz_trials_jsonl "$work/trials.jsonl" "$root"/tests/data/corrupt_trials/*

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
status=0
targets="${FUZZ_TARGETS:-fuzz_mesh_import fuzz_object_annotation fuzz_camera_json \
  fuzz_frame_images fuzz_classifier_file fuzz_bop_scene fuzz_trials_jsonl}"
if [ -n "${FUZZ_RUNS:-}" ]; then
  budget=(-runs="$FUZZ_RUNS")
  budget_text="$FUZZ_RUNS runs"
else
  budget=(-max_total_time="$seconds")
  budget_text="${seconds} s"
fi
for target in $targets; do
  log="$work/$target.log"
  started=$SECONDS
  # Inputs up to 16 KiB: a seed longer than that is cut, and the importers' header and first
  # records are where the checks and most of the parsing are.
  if "$fuzz_build/fuzz/$target" "${budget[@]}" -timeout=30 -rss_limit_mb=4096 \
       -max_len=16384 -artifact_prefix="$findings/$target-" -print_final_stats=1 \
       "$work/corpus/$target" > "$log" 2>&1; then
    runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)"
    echo "fuzz: $target: ${runs:-?} runs in $((SECONDS - started)) s (budget ${budget_text}), no finding"
  else
    echo "fuzz: $target: FOUND a problem (input kept in $findings):"
    grep -E "ERROR|SUMMARY|Test unit written|deadly signal|timeout" "$log" | head -8
    status=1
  fi
done
exit $status
