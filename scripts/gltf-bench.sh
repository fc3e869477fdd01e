#!/usr/bin/env bash
# glTF export of 100 spiders walking 10 s on the playground (tarsus-sim --gltf): file
# size and the times tarsus-sim reports (record: every frame's sampling, summed; build:
# the glTF model, keyframe reduction included; write: serialising and the atomic save).
# Each configuration runs RUNS times (default 5), alternating; medians go to
# bench/results/gltf-export.json and .md with the machine's description.
#   bash scripts/gltf-bench.sh [BUILD_DIR] [RUNS]
set -euo pipefail
build="${1:-build/release}"
runs="${2:-5}"
sim="$build/bin/tarsus-sim"
res="bench/results"
[[ -x "$sim" ]] || { echo "gltf-bench: error: $sim is not built" >&2; exit 1; }
mkdir -p "$res"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
configs=("full:" "reduced-1mm:--gltf-tolerance-mm 1" "30hz:--gltf-fps 30")
for ((r = 0; r < runs; ++r)); do
  for c in "${configs[@]}"; do
    name="${c%%:*}"
    flags="${c#*:}"
    # shellcheck disable=SC2086
    "$sim" --creature spider --count 100 --seconds 10 --threads 2 --gltf "$tmp/$name.glb" $flags |
      grep '  gltf:' | sed "s/^/$name /" >> "$tmp/lines.txt"
  done
done
/usr/bin/python3 - "$tmp/lines.txt" "$res" "$runs" <<'PY'
import json, re, statistics, subprocess, sys
lines, res, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
rows = {}
pat = re.compile(r"^(\S+)\s+gltf: \S+: (\d+) creatures, (\d+) frames, (\d+) nodes, (\d+) joints, "
                 r"(\d+) channels, (\d+) keys \((\d+) before reduction\), ([\d.]+) MB; record ([\d.]+) s, "
                 r"build ([\d.]+) s, write ([\d.]+) s")
for line in open(lines):
    m = pat.match(line.strip())
    if not m:
        continue
    g = m.groups()
    rows.setdefault(g[0], []).append({
        "creatures": int(g[1]), "frames": int(g[2]), "nodes": int(g[3]), "joints": int(g[4]),
        "channels": int(g[5]), "keys": int(g[6]), "keys_unreduced": int(g[7]), "mb": float(g[8]),
        "record_s": float(g[9]), "build_s": float(g[10]), "write_s": float(g[11])})
out = {"scene": "playground", "creatures": "100 spiders", "seconds": 10, "dt": "1/60",
       "threads": 2, "runs": runs, "machine": subprocess.run(["bash", "scripts/machine-info.sh"],
       capture_output=True, text=True).stdout.strip().splitlines(), "configs": {}}
md = ["# glTF export: 100 spiders x 10 s (tarsus-sim --gltf)", "",
      "`bash scripts/gltf-bench.sh` (medians of %d alternating runs; machine below)." % runs, "",
      "| config | file MB | keys | export s (build + write) | build s | write s | record s (all frames) |",
      "|---|---|---|---|---|---|---|"]
for name, rs in rows.items():
    med = lambda k: statistics.median(r[k] for r in rs)
    export = statistics.median(r["build_s"] + r["write_s"] for r in rs)
    out["configs"][name] = {"mb": med("mb"), "keys": med("keys"), "keys_unreduced": med("keys_unreduced"),
                            "export_s_median": export, "export_s_max": max(r["build_s"] + r["write_s"] for r in rs),
                            "build_s_median": med("build_s"), "write_s_median": med("write_s"),
                            "record_s_median": med("record_s"), "runs": rs}
    md.append("| %s | %.2f | %d of %d | %.3f | %.3f | %.3f | %.3f |" % (
        name, med("mb"), med("keys"), med("keys_unreduced"), export, med("build_s"), med("write_s"), med("record_s")))
md += ["", "Machine:", "", "```"] + out["machine"] + ["```", ""]
json.dump(out, open(res + "/gltf-export.json", "w"), indent=2)
open(res + "/gltf-export.md", "w").write("\n".join(md))
print("\n".join(md))
PY
