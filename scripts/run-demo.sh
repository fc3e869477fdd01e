#!/usr/bin/env bash
# Runs the main program for `make demo`. With a display it opens the demo window;
# without one it runs the demo headless under xvfb-run for a few seconds and
# prints the screenshot's path. Until the demo is built, it runs the main program
# that exists, and says which.
set -euo pipefail
build="${1:-build/release}"
bin="$build/bin"
out="$build/demo-output"
mkdir -p "$out"

if [[ -x "$bin/tarsus-demo" ]]; then
  if [[ -n "${DISPLAY:-}" || -n "${WAYLAND_DISPLAY:-}" ]]; then
    exec "$bin/tarsus-demo"
  fi
  shot="$out/demo.png"
  echo "make demo: no display; running tarsus-demo headless under xvfb-run"
  xvfb-run -a -s "-screen 0 1280x720x24" "$bin/tarsus-demo" --frames 240 --screenshot "$shot"
  echo "make demo: screenshot written to $shot"
elif [[ -x "$bin/tarsus-sim" ]]; then
  echo "make demo: tarsus-demo is not built yet; running the headless simulator tarsus-sim"
  "$bin/tarsus-sim" --seconds 10 --json "$out/sim-report.json"
  echo "make demo: report written to $out/sim-report.json"
elif [[ -x "$bin/tarsus-terrain" && -x "$bin/tarsus-ik-bench" ]]; then
  echo "make demo: tarsus-demo and tarsus-sim are not built yet; running what exists:"
  echo "make demo: 1) tarsus-terrain generates the playground terrain"
  "$bin/tarsus-terrain" generate playground --seed 1 --out "$out/playground.obj"
  "$bin/tarsus-terrain" info "$out/playground.obj"
  echo "make demo: 2) tarsus-ik-bench compares the IK solvers (quick run)"
  "$bin/tarsus-ik-bench" --quick --json "$out/ik-bench.json"
  echo "make demo: terrain at $out/playground.obj, IK table at $out/ik-bench.json"
elif [[ -x "$bin/tarsus-ik-bench" ]]; then
  echo "make demo: only tarsus-ik-bench is built yet; running it (quick)"
  "$bin/tarsus-ik-bench" --quick --json "$out/ik-bench.json"
elif [[ -x "$bin/tarsus-terrain" ]]; then
  echo "make demo: only tarsus-terrain is built yet; generating the playground terrain"
  "$bin/tarsus-terrain" generate playground --seed 1 --out "$out/playground.obj"
  "$bin/tarsus-terrain" info "$out/playground.obj"
else
  echo "make demo: error: no tarsus program is built yet (looked in $bin)" >&2
  exit 1
fi
