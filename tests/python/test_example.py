"""The worked example, python/examples/gait_sweep.py, run small: it writes a CSV with one
row per gait setting and a PNG plot."""

import csv
import math
import os
import subprocess
import sys

SOURCE_DIR = os.environ["TARSUS_SOURCE_DIR"]


def test_gait_sweep_writes_a_csv_and_a_plot(tmp_path):
    script = os.path.join(SOURCE_DIR, "python", "examples", "gait_sweep.py")
    done = subprocess.run([sys.executable, script, "--quick", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "gait_sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    strides = {r["stride_scale"] for r in rows}
    duties = {r["duty_factor_slow"] for r in rows}
    assert len(strides) >= 2 and len(duties) >= 2 and len(rows) == len(strides) * len(duties)
    for r in rows:
        assert float(r["speed_mps"]) > 0 and math.isfinite(float(r["ik_error_mm_p99"]))
        assert int(r["nan_count"]) == 0
    with open(tmp_path / "gait_sweep.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
