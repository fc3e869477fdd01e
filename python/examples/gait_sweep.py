#!/usr/bin/python3
"""A gait-parameter sweep: how a spider's speed and footing change with its tripod gait's
stride length and duty factor, over rolling hills and several seeds.

Every setting of (stride_scale, duty_factor_slow) walks a spider toward a goal far away
for a few simulated seconds; the run records its mean speed, steps, stance slide,
penetration, IK error and footstep failures. One CSV row per setting (the worst of the
seeds for maxima, totals for counts, means otherwise), and a plot of speed and IK error against the two parameters.

    PYTHONPATH=build/release /usr/bin/python3 python/examples/gait_sweep.py --out sweep/
    # sweep/gait_sweep.csv, sweep/gait_sweep.png; --quick runs a 2 x 2 sweep in seconds
"""

import argparse
import csv
import math
import os
import sys

import numpy as np

import tarsus


def walk(gait, spider, world, seed, seconds):
    """One spider walking along +x for `seconds`; returns its numbers."""
    crowd = tarsus.Crowd(world, seed=seed)
    cid = crowd.spawn(spider, gait, position_ws=(-4.0, 0.0, 0.0), heading_rad=0.5 * math.pi)
    crowd.set_goal(cid, (40.0, 0.0, 0.0))  # out of reach: it walks the whole run
    start = np.array(crowd.state(cid)["position_ws"])
    crowd.step(1 / 60, frames=int(seconds * 60))
    state, m = crowd.state(cid), crowd.metrics()
    end = np.array(state["position_ws"])
    return {
        "speed_mps": float(np.linalg.norm((end - start)[[0, 2]])) / seconds,
        "steps_per_s": m.steps_taken / seconds,
        "stance_slide_mm_max": m.stance_slide_mm_max,
        "penetration_mm_max": m.penetration_mm_max,
        "ik_error_mm_p99": m.ik_error_mm_p99,
        "footstep_failures": m.footstep_failures,
        "nan_count": m.nan_count,
    }


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="gait_sweep", help="folder for the CSV and the PNG")
    parser.add_argument("--quick", action="store_true", help="a 2 x 2 sweep, one seed, 3 s")
    args = parser.parse_args(argv)

    strides = [0.6, 1.2] if args.quick else [0.5, 0.7, 0.9, 1.1, 1.3]
    duties = [0.55, 0.75] if args.quick else [0.55, 0.6, 0.65, 0.7, 0.75, 0.8]
    seeds = [1] if args.quick else [1, 2, 3]
    seconds = 3.0 if args.quick else 8.0

    spider = tarsus.Creature.load("spider")
    tripod = tarsus.Gait.load("tripod")
    world = tarsus.World.generate("hills", seed=5, size_m=96.0, cells=384)
    os.makedirs(args.out, exist_ok=True)

    rows = []
    for stride in strides:
        for duty in duties:
            # Keep the fast duty factor at most the slow one (a gait rule).
            gait = tripod.replace(stride_scale=stride, duty_factor_slow=duty,
                                  duty_factor_fast=min(duty, tripod.to_dict()["duty_factor_fast"]))
            runs = [walk(gait, spider, world, seed, seconds) for seed in seeds]
            row = {"stride_scale": stride, "duty_factor_slow": duty}
            for key in runs[0]:  # worst of the seeds, total counts, mean rates
                values = [r[key] for r in runs]
                if key.endswith("_max"):
                    row[key] = max(values)
                elif key in ("footstep_failures", "nan_count"):
                    row[key] = sum(values)
                else:
                    row[key] = sum(values) / len(values)
            rows.append(row)
            print(f"stride {stride:.2f}, duty {duty:.2f}: {row['speed_mps']:.3f} m/s, "
                  f"IK p99 {row['ik_error_mm_p99']:.3f} mm", flush=True)

    csv_path = os.path.join(args.out, "gait_sweep.csv")
    with open(csv_path + ".tmp", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(csv_path + ".tmp", csv_path)  # a failed run leaves the old file

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, key, label in ((axes[0], "speed_mps", "mean speed (m/s)"),
                           (axes[1], "ik_error_mm_p99", "IK error p99 (mm)")):
        grid = np.array([[r[key] for r in rows if r["stride_scale"] == s] for s in strides])
        # Cells centred on the swept values (the grids are evenly spaced).
        dd, ds = (duties[-1] - duties[0]) / (len(duties) - 1), (strides[-1] - strides[0]) / (len(strides) - 1)
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis",
                          extent=(duties[0] - dd / 2, duties[-1] + dd / 2,
                                  strides[0] - ds / 2, strides[-1] + ds / 2))
        ax.set_xlabel("duty factor (slow)")
        ax.set_ylabel("stride (leg spans)")
        ax.set_title(label)
        fig.colorbar(image, ax=ax)
    fig.suptitle(f"spider, tripod gait, hills, {len(seeds)} seed(s), {seconds:g} s per run")
    png_path = os.path.join(args.out, "gait_sweep.png")
    fig.savefig(png_path + ".tmp.png", dpi=100)
    os.replace(png_path + ".tmp.png", png_path)
    print(f"wrote {csv_path} and {png_path}")


if __name__ == "__main__":
    main(sys.argv[1:])
