"""Walking a spider to a goal through the Python module, as the C++ shipped-creature
test does (tests/locomotion/shipped_creatures_test.cpp): the goal 12 leg spans away, or
35 % of what the creature's top speed covers in the 10 s run; the start a little off the
x axis, facing about +x. Terrains are height fields built with numpy and handed to
World.from_triangles."""

import math

import numpy as np

import tarsus

DT = 1.0 / 60.0
FRAMES = 600
CELL_M = 0.1


def terrain_heights(kind, creature, rng, size_m):
    """(rows, cols) heights of a square grid of size_m centred on the origin."""
    n = int(round(size_m / CELL_M)) + 1
    x = (np.arange(n) - (n - 1) / 2) * CELL_M
    xx, zz = np.meshgrid(x, x)  # rows along z, columns along x
    desc = creature.to_dict()
    h = desc["standing_height_m"]
    span = creature.leg_span_m
    if kind == "flat":
        return np.zeros_like(xx)
    if kind == "hills":
        # Three random waves 8 spans long, scaled to one standing height at most.
        field = np.zeros_like(xx)
        for _ in range(3):
            angle, phase = rng.uniform(0, 2 * math.pi, size=2)
            k = 2 * math.pi / (8 * span)
            field += np.sin(k * (math.cos(angle) * xx + math.sin(angle) * zz) + phase)
        return h * field / 3
    if kind == "ramp":
        # Up along +x at 80 % of the creature's slope limit, over the middle of the walk.
        slope = math.tan(0.8 * desc["max_slope_rad"])
        d = goal_distance(creature)
        return slope * np.clip(xx + 0.25 * d, 0, 0.5 * d)
    raise ValueError(kind)


def goal_distance(creature):
    return min(12 * creature.leg_span_m, 0.35 * creature.to_dict()["max_speed_mps"] * FRAMES * DT)


def walk(kind, seed, creature_name="spider"):
    """Walks one creature; returns what the quality bars look at."""
    rng = np.random.default_rng(seed)
    creature = tarsus.Creature.load(creature_name)
    gait = tarsus.Gait.load(creature.default_gait)
    d = goal_distance(creature)
    size = 3 * d + 8 * creature.leg_span_m
    heights = terrain_heights(kind, creature, rng, size)
    world = tarsus.World.from_triangles(*tarsus.heightfield(heights, CELL_M))
    crowd = tarsus.Crowd(world, seed=seed)
    z = rng.uniform(-0.5, 0.5) * creature.leg_span_m

    def ground(x):
        return world.raycast((x, 100.0, z), (0, -1, 0))["point_ws"]

    start, goal = ground(-0.5 * d), ground(0.5 * d)
    cid = crowd.spawn(creature, gait, position_ws=start,
                      heading_rad=0.5 * math.pi + rng.uniform(-0.3, 0.3))
    crowd.set_goal(cid, goal)
    pose = crowd.pose(cid)
    touchdowns = np.zeros(len(pose.leg_in_stance), dtype=int)
    swinging = ~pose.leg_in_stance
    finite = True

    def planar(p):
        return math.hypot(p[0] - goal[0], p[2] - goal[2])

    start_distance = planar(crowd.state(cid)["position_ws"])
    for _ in range(FRAMES):
        crowd.step(DT)
        crowd.pose(cid, out=pose)  # the same arrays, refilled
        touchdowns += swinging & pose.leg_in_stance
        swinging = ~pose.leg_in_stance
        finite = finite and bool(np.isfinite(pose.joint_positions_ws).all())
    return {
        "metrics": crowd.metrics(),
        "touchdowns": touchdowns,
        "finite": finite,
        "start_distance_m": start_distance,
        "end_distance_m": planar(crowd.state(cid)["position_ws"]),
        "pose_hash": crowd.pose_hash(),
    }
