"""The Python module's surface over the C API: version, assets, numpy poses (filled in
place, views without copies), creature and gait descriptions both ways, obstacles."""

import math
import os

import numpy as np
import pytest

import tarsus


def test_version_is_the_projects():
    assert tarsus.__version__ == os.environ["TARSUS_EXPECTED_VERSION"]


def test_assets_dir_holds_the_shipped_creatures():
    assert os.path.isfile(os.path.join(tarsus.assets_dir(), "creatures", "spider.json"))


@pytest.fixture
def walking():
    world = tarsus.World.generate("hills", seed=2, size_m=24.0, cells=96)
    spider = tarsus.Creature.load("spider")
    crowd = tarsus.Crowd(world, seed=2)
    ids = [crowd.spawn(spider, tarsus.Gait.load("tripod"), position_ws=(x, 0, 0), heading_rad=0.5 * math.pi)
           for x in (-2.0, 0.0, 2.0)]
    for i in ids:
        crowd.set_goal(i, (6.0, 0.0, 0.0))
    crowd.step(1 / 60, frames=90)
    return crowd, ids


def test_pose_arrays_are_consistent(walking):
    crowd, ids = walking
    p = crowd.pose(ids[0])
    legs = len(p.leg_joint_counts)
    assert legs == 8
    assert p.joint_positions_ws.shape == (int(p.leg_joint_counts.sum()), 3)
    assert p.bone_rotations_ws.shape == (int(p.leg_joint_counts.sum()) - legs, 4)
    assert p.leg_in_stance.dtype == np.bool_
    for q in (p.body_rotations_ws, p.bone_rotations_ws, p.bone_rotations_ls, p.leg_root_rotations_ws):
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-4)
    assert ((p.leg_phases >= 0) & (p.leg_phases < 1)).all()
    # A planted foot is at its target; every leg's hip hangs on the body.
    feet = np.array([p.leg_joints(i)[-1] for i in range(legs)])
    planted = p.leg_in_stance
    np.testing.assert_allclose(feet[planted], p.leg_targets_ws[planted], atol=2e-3)
    hips = np.array([p.leg_joints(i)[0] for i in range(legs)])
    assert (np.linalg.norm(hips - p.body_positions_ws[0], axis=1) < 0.5).all()


def test_pose_out_refills_the_same_arrays_and_leg_joints_is_a_view(walking):
    crowd, ids = walking
    p = crowd.pose(ids[1])
    buffers = [a.ctypes.data for a in (p.joint_positions_ws, p.leg_in_stance, p.bone_rotations_ls)]
    before = p.joint_positions_ws.copy()
    crowd.step(1 / 60, frames=10)
    assert crowd.pose(ids[1], out=p) is p
    assert [a.ctypes.data for a in (p.joint_positions_ws, p.leg_in_stance, p.bone_rotations_ls)] == buffers
    assert not np.array_equal(before, p.joint_positions_ws)  # the legs moved
    assert np.shares_memory(p.leg_joints(3), p.joint_positions_ws)


def test_bodies_and_state_agree(walking):
    crowd, ids = walking
    positions, rotations = crowd.bodies()
    assert list(crowd.ids()) == ids and positions.shape == (3, 3) and rotations.shape == (3, 4)
    for row, i in enumerate(ids):
        s = crowd.state(i)
        np.testing.assert_allclose(positions[row], s["position_ws"], atol=1e-6)
        assert s["lod"] == "full" and s["steps_taken"] > 0 and 0 < s["duty_factor"] < 1


def test_creature_and_gait_descriptions_round_trip(tmp_path):
    spider = tarsus.Creature.load("spider")
    d = spider.to_dict()
    assert tarsus.Creature.from_dict(d).to_dict() == d
    for leg in d["legs"]:
        for seg in leg["segments"]:
            seg["length_m"] *= 1.5
    longer = tarsus.Creature.from_dict(d)
    assert longer.leg_span_m == pytest.approx(spider.leg_span_m, rel=1e-6)  # rest feet unchanged
    path = str(tmp_path / "long-spider.json")
    longer.save(path)
    assert tarsus.Creature.load(path).to_dict() == longer.to_dict()

    tripod = tarsus.Gait.load("tripod")
    fast = tripod.replace(stride_scale=1.2, duty_factor_fast=0.45)
    assert fast.to_dict()["stride_scale"] == pytest.approx(1.2)
    assert fast.to_dict()["pattern"] == "tripod"
    explicit = tarsus.Gait.from_dict({"pattern": "explicit", "phase_offsets": [i / 8 for i in range(8)]})
    assert explicit.to_dict()["phase_offsets"] == pytest.approx([i / 8 for i in range(8)])
    gpath = str(tmp_path / "fast.json")
    fast.save(gpath)
    assert tarsus.Gait.load(gpath).to_dict() == fast.to_dict()


def test_obstacles_move_and_are_seen_by_rays():
    world = tarsus.World.generate("flat", seed=1, size_m=20.0, cells=8)
    box = world.add_obstacle(shape="box", half_extents_m=(0.5, 0.5, 0.5), motion="user",
                             position_ws=(2, 0.5, 0), tag="forbidden")
    hit = world.raycast((2, 5, 0), (0, -1, 0))
    assert hit["geometry_id"] == box and hit["tag"] == "forbidden"
    assert hit["point_ws"][1] == pytest.approx(1.0, abs=1e-4)
    world.move_obstacle(box, (-2, 0.5, 0))
    assert world.raycast((2, 5, 0), (0, -1, 0))["geometry_id"] == 0  # the terrain now
    assert world.raycast((-2, 5, 0), (0, -1, 0))["geometry_id"] == box
    mover = world.add_obstacle(shape="sphere", radius_m=0.4, motion="path",
                               path_ws=[(0, 0.4, 5), (4, 0.4, 5)], speed_m_s=1.0, loop=False)
    world.update(2.0)  # 2 m along the path
    hit = world.raycast((2, 5, 5), (0, -1, 0))
    assert hit["geometry_id"] == mover
    assert world.raycast((6, 5, 5), (0, -1, 0), max_distance_m=3.0) is None
