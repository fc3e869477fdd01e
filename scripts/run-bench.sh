#!/usr/bin/env bash
# Runs every benchmark program that is built, writing results under bench/results/.
set -euo pipefail
build="${1:-build/release}"
bin="$build/bin"
res="bench/results"
mkdir -p "$res"
ran=0
if [[ -x "$bin/tarsus-ik-bench" ]]; then
  "$bin/tarsus-ik-bench" --json "$res/ik-bench.json"; ran=1
fi
if [[ -x "$bin/tarsus-world-bench" ]]; then
  "$bin/tarsus-world-bench" --benchmark_out="$res/world-bench.json" --benchmark_out_format=json; ran=1
fi
if [[ -x "$bin/tarsus-bench" ]]; then
  "$bin/tarsus-bench" --json "$res/crowd-bench.json" --csv "$res/crowd-bench.csv" --plot "$res"; ran=1
fi
if [[ -x "$bin/tarsus-sim" ]]; then
  bash scripts/gltf-bench.sh "$build"; ran=1
fi
if [[ $ran -eq 0 ]]; then
  echo "make bench: error: no benchmark program is built yet (looked in $bin)" >&2
  exit 1
fi
bash scripts/machine-info.sh > "$res/machine.txt"
echo "make bench: results in $res/"
