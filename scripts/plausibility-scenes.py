#!/usr/bin/python3
"""Plausibility metrics of tarsus-sim on the shipped scenes, as Markdown tables.

Runs every scene of assets/scenes (as shipped, and with each shipped creature alone in
groups of 3 where the scene's first group stands, --creature NAME) over seeds 1..N and
prints, per scene and per creature on each scene, the worst maxima and the mean shares
over the seeds. The numbers are the report's `metrics` (docs/file-formats.md).

    /usr/bin/python3 scripts/plausibility-scenes.py [--build build/release] [--seeds 6]
        [--seconds 10] [--threads 2] [--scenes flat,stairs] [--creatures spider,ant]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (report key, column title, how seeds combine: "max", "mean" (shares, as %) or "sum")
COLUMNS = [
    ("joint_limit_beyond_2deg_share", "limits >2°", "mean"),
    ("joint_limit_deg_max", "limit max °", "max"),
    ("leg_contact_share", "leg contacts", "mean"),
    ("leg_contact_depth_mm_max", "contact mm", "max"),
    ("foot_order_swap_share", "foot swaps", "mean"),
    ("tilt_rate_degps_p99", "tilt p99 °/s", "max"),
    ("vertical_accel_g_max", "accel max g", "max"),
    ("vertical_accel_over_3g", "frames >3 g", "sum"),
    ("height_jump_mm_max", "jump mm", "max"),
    ("few_planted_share", "<3 planted", "mean"),
    ("body_overlap_pair_frames", "body overlaps", "sum"),
    ("joints_inside", "joints inside", "sum"),
    ("feet_contact_pair_frames", "feet touching", "sum"),
    ("goal_reached_share", "goals reached", "mean"),
    ("progress_share", "progress", "mean"),
    ("stuck_s", "stuck s", "sum"),
    ("stance_slide_mm_max", "slide mm", "max"),
    ("penetration_mm_max", "pen mm", "max"),
    ("ik_error_mm_p99", "ik p99 mm", "max"),
]


def run(sim, scene, seed, seconds, threads, creature=None):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "r.json")
        cmd = [sim, "--scene", scene, "--seed", str(seed), "--seconds", str(seconds),
               "--threads", str(threads), "--json", out]
        if creature:
            cmd += ["--creature", creature]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"plausibility-scenes: {' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
        with open(out) as f:
            return json.load(f)


def combine(reports):
    row = {}
    for key, _, how in COLUMNS:
        vals = [r["metrics"][key] for r in reports]
        row[key] = max(vals) if how == "max" else sum(vals) if how == "sum" else sum(vals) / len(vals)
    row["lost"] = sum(r["lost_count"] for r in reports)
    return row


def cell(key, how, v):
    if how == "mean":
        return f"{100.0 * v:.1f}%"
    if how == "sum":
        return f"{v:.0f}" if key != "stuck_s" else f"{v:.1f}"
    return f"{v:.3f}" if v < 1 else f"{v:.1f}"


def table(title, rows):
    print(f"\n### {title}\n")
    print("| " + " | ".join(["run"] + [c[1] for c in COLUMNS] + ["lost"]) + " |")
    print("|" + "---|" * (len(COLUMNS) + 2))
    for name, row in rows:
        print("| " + " | ".join([name] + [cell(k, h, row[k]) for k, _, h in COLUMNS] +
                                [str(row["lost"])]) + " |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", default="")
    ap.add_argument("--creatures", default="")
    a = ap.parse_args()
    sim = os.path.join(a.build, "bin", "tarsus-sim")
    if not os.access(sim, os.X_OK):
        sys.exit(f"plausibility-scenes: no {sim} (build tarsus-sim first)")
    scene_dir = os.path.join(ROOT, "assets", "scenes")
    scenes = a.scenes.split(",") if a.scenes else sorted(
        f[:-5] for f in os.listdir(scene_dir) if f.endswith(".json"))
    creatures = a.creatures.split(",") if a.creatures else sorted(
        f[:-5] for f in os.listdir(os.path.join(ROOT, "assets", "creatures")) if f.endswith(".json"))
    seeds = range(1, a.seeds + 1)
    print(f"Seeds 1..{a.seeds}, {a.seconds:g} s each, {a.threads} threads; shares are means over "
          "the seeds, maxima the worst, counts summed.")
    rows = []
    for s in scenes:
        path = os.path.join(scene_dir, s + ".json")
        rows.append((s, combine([run(sim, path, k, a.seconds, a.threads) for k in seeds])))
    table("Per scene (as shipped)", rows)
    for s in scenes:
        path = os.path.join(scene_dir, s + ".json")
        rows = [(c, combine([run(sim, path, k, a.seconds, a.threads, c) for k in seeds]))
                for c in creatures]
        table(f"Per creature on {s} (3 of it where the scene's first group stands)", rows)


if __name__ == "__main__":
    main()
