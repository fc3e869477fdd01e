#!/usr/bin/env bash
# Instructions and rays per creature-step, in all and per stage of the frame, counted by
# callgrind over tarsus-bench (instruction counts do not depend on the machine's load).
#
#   bash scripts/bench-instructions.sh [--build DIR] [--species NAME] [--creatures N]
#                                      [--seconds S] [--json FILE]
#
# Defaults: build/release, 100 spiders, one thread, LOD off, quality metrics on, 0.5 s
# measured. --json writes the figures (with the commit and the machine) to FILE.
set -euo pipefail
build=build/release species=spider creatures=100 seconds=0.5 json=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --species) species=$2; shift 2 ;;
    --creatures) creatures=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --json) json=$2; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench-instructions: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
bench="$build/bin/tarsus-bench"
[[ -x "$bench" ]] || { echo "bench-instructions: no $bench: build first (make build)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "bench-instructions: valgrind is missing" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tmp=$(mktemp -d)
trap '[[ -n "${KEEP_PROFILE:-}" ]] && cp "$tmp/cg" "$KEEP_PROFILE"; rm -rf "$tmp"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$bench" --creatures "$creatures" \
  --threads 1 --lod off --species "$species" --seconds "$seconds" --budget 0 \
  --json "$tmp/bench.json" >"$tmp/log" 2>&1 || { cat "$tmp/log" >&2; exit 1; }
callgrind_annotate --inclusive=yes --threshold=100 "$tmp/cg" >"$tmp/annotate" 2>/dev/null
python3 - "$tmp/annotate" "$tmp/bench.json" "$json" "$species" "$(git -C "$here/.." rev-parse --short HEAD 2>/dev/null || echo unknown)" "$(bash "$here/machine-info.sh" 2>/dev/null | grep -E '^(cpu|cores|memory|os):' | paste -sd ';' || true)" <<'PY'
import json, re, sys
annotate, bench_json, out, species, commit, machine = sys.argv[1:7]
text = open(annotate).read()
def inclusive(symbol):
    best = 0
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+\S*?" + re.escape(symbol) + r"\(", line)
        if m: best = max(best, int(m.group(1).replace(",", "")))
    return best
run = json.load(open(bench_json))["runs"][0]
steps, n = run["steps"], run["creatures"]
# Crowd::step also runs the measured warm-up; the bench reports how many steps it took.
calls = steps + run.get("warmup_steps", 0)
total = inclusive("tarsus::loco::Crowd::step")
plaus = inclusive("tarsus::loco::PlausibilityTracker::measureCreature") + inclusive(
    "tarsus::loco::PlausibilityTracker::measureCrowd")
per = lambda ir: ir / (calls * n)
stages = run.get("frame_stages", {})
# In the frame's order (the JSON object lists them by name).
order = ["controller", "gait", "support", "hazards", "planner", "swing", "pelvis", "legs",
         "recovery", "ground", "metrics", "debug"]
rows = []
for name in sorted(stages, key=lambda k: order.index(k) if k in order else len(order)):
    v = stages[name]
    fn = {"legs": "stageLegs", "ground": "stageGroundContact", "debug": "stageDebugDraw"}.get(
        name, "stage" + name.capitalize())
    rows.append((name, per(inclusive("tarsus::loco::" + fn)), v["rays"] / n))
rays = run["rays_per_step"] / n
print(f"{per(total):,.0f} instructions and {rays:.1f} rays per {species}-step "
      f"({calls} steps x {n} {species}s, 1 thread, LOD off, quality metrics on)")
print(f"{'stage':<12}{'instructions':>14}{'rays':>8}")
for name, ir, r in rows:
    print(f"{name:<12}{ir:>14,.0f}{r:>8.2f}")
print(f"{'plausibility':<12}{per(plaus):>14,.0f}{0:>8.2f}   (the plausibility metrics' passes)")
if out:
    json.dump({"commit": commit, "machine": machine, "species": species, "creatures": n,
               "steps": calls, "instructions_per_step": round(per(total)),
               "rays_per_step": round(rays, 2),
               "stages": {name: {"instructions": round(ir), "rays": round(r, 2)}
                          for name, ir, r in rows},
               "plausibility_instructions": round(per(plaus))},
              open(out, "w"), indent=2)
    print(f"written: {out}")
PY
