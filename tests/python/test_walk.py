"""A spider walked to a goal on meshes built in numpy, over seeds, against the quality
bars of the C++ tests: stance slide <= 0.1 mm, penetration <= 5 mm, IK error p99 <= 1 mm,
no NaN, every leg steps, at least half the way to the goal in the time given."""

import pytest

from walks import walk

SEEDS = range(1, 5)


@pytest.mark.parametrize("kind", ["flat", "hills", "ramp"])
@pytest.mark.parametrize("seed", SEEDS)
def test_spider_walks_to_the_goal_within_the_quality_bars(kind, seed):
    r = walk(kind, seed)
    m = r["metrics"]
    report = f"{kind}, seed {seed}: {m.to_dict()}, distance {r['start_distance_m']:.3f} -> {r['end_distance_m']:.3f} m"
    assert m.stance_slide_mm_max <= 0.1, report
    assert m.penetration_mm_max <= 5.0, report
    assert m.ik_error_mm_p99 <= 1.0, report
    assert m.nan_count == 0, report
    assert r["finite"], report
    assert r["touchdowns"].min() >= 1, report
    assert r["end_distance_m"] <= 0.5 * r["start_distance_m"], report


def test_same_seed_same_pose_hash_different_seed_another():
    a, b, c = walk("hills", 7), walk("hills", 7), walk("hills", 8)
    assert a["pose_hash"] == b["pose_hash"]
    assert a["pose_hash"] != c["pose_hash"]
