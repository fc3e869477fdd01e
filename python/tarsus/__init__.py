"""tarsus: procedural locomotion of many-legged creatures, from Python.

The classes are bindings of tarsus's C API (tarsus/c/tarsus.h), so they check and
report bad input the same way: every failed call raises tarsus.Error, whose message
names the function and the field and whose ``status`` is the C status name.

    import tarsus
    world = tarsus.World.from_triangles(*tarsus.heightfield(heights, cell_m=0.25))
    spider = tarsus.Creature.load("spider")
    crowd = tarsus.Crowd(world, seed=1)
    cid = crowd.spawn(spider, tarsus.Gait.load(spider.default_gait), position_ws=(0, 0, 0))
    crowd.set_goal(cid, (5, 0, 0))
    crowd.step(1 / 60, frames=600)
    pose = crowd.pose(cid)              # numpy arrays; crowd.pose(cid, out=pose) refills them
    print(crowd.metrics().penetration_mm_max)
"""

import numpy as _np

from ._tarsus import (  # noqa: F401  (the public names)
    Creature,
    Crowd,
    Error,
    Gait,
    Metrics,
    Pose,
    World,
    __version__,
    assets_dir,
)


def heightfield(heights, cell_m, origin_xz=None):
    """A terrain mesh from a height grid: (positions, triangles) for World.from_triangles.

    heights: (rows, cols) heights in meters, row i at z = origin_z + i * cell_m, column j
    at x = origin_x + j * cell_m; origin_xz defaults to centring the grid on (0, 0).
    Triangles are counter-clockwise seen from above (+y).
    """
    h = _np.asarray(heights, dtype=_np.float32)
    if h.ndim != 2 or h.shape[0] < 2 or h.shape[1] < 2:
        raise ValueError("heights: expected a (rows, cols) array with rows, cols >= 2")
    if not (cell_m > 0):
        raise ValueError("cell_m: must be > 0")
    rows, cols = h.shape
    if origin_xz is None:
        origin_xz = (-0.5 * (cols - 1) * cell_m, -0.5 * (rows - 1) * cell_m)
    z, x = _np.meshgrid(_np.arange(rows, dtype=_np.float32), _np.arange(cols, dtype=_np.float32),
                        indexing="ij")
    positions = _np.stack([origin_xz[0] + x * cell_m, h, origin_xz[1] + z * cell_m], axis=-1)
    i = _np.arange(rows - 1)[:, None] * cols + _np.arange(cols - 1)[None, :]
    a, b, c, d = i, i + 1, i + cols, i + cols + 1  # (x, z), (x+1, z), (x, z+1), (x+1, z+1)
    # Seen from +y with x right and z down the page, a -> c -> b turns counter-clockwise.
    triangles = _np.concatenate([_np.stack([a, c, b], -1).reshape(-1, 3),
                                 _np.stack([b, c, d], -1).reshape(-1, 3)])
    return positions.reshape(-1, 3), triangles.astype(_np.uint32)
