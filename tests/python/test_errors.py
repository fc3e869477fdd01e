"""Bad calls through the Python module: each raises tarsus.Error (a RuntimeError) whose
message is one line naming the C function and the field, and whose status is the C API's
code; keyword and shape mistakes raise TypeError or ValueError naming the argument.
None of them changes the crowd, which still walks afterwards."""

import math
import os

import numpy as np
import pytest

import tarsus

SOURCE_DIR = os.environ["TARSUS_SOURCE_DIR"]
BAD_CREATURE = os.path.join(SOURCE_DIR, "tests", "apps", "data", "bad_creature.json")


@pytest.fixture
def scene():
    world = tarsus.World.generate("flat", seed=1, size_m=20.0, cells=8)
    spider = tarsus.Creature.load("spider")
    tripod = tarsus.Gait.load("tripod")
    crowd = tarsus.Crowd(world, seed=1)
    cid = crowd.spawn(spider, tripod)
    return world, spider, tripod, crowd, cid


def raises(status, *mentions):
    """Checks the tarsus.Error of a call: its status and the words its message holds."""

    class Check:
        def __enter__(self):
            self.ctx = pytest.raises(tarsus.Error)
            self.info = self.ctx.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self.ctx.__exit__(*exc)
            e = self.info.value
            message = str(e)
            assert e.status == status, message
            assert isinstance(e, RuntimeError)
            assert message.startswith("tarsus_") and "\n" not in message, message
            for word in mentions:
                assert word in message, message
            return handled

    return Check()


def test_null_handles(scene):
    world, spider, tripod, crowd, cid = scene
    with raises("TARSUS_ERROR_NULL_ARGUMENT", "creature"):
        crowd.spawn(None, tripod)
    with raises("TARSUS_ERROR_NULL_ARGUMENT", "gait"):
        crowd.spawn(spider, None)
    with raises("TARSUS_ERROR_NULL_ARGUMENT", "gait"):
        crowd.set_gait(cid, None)
    with raises("TARSUS_ERROR_NULL_ARGUMENT", "world"):
        tarsus.Crowd(None)


def test_non_finite_values(scene):
    world, spider, tripod, crowd, cid = scene
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "goal_ws", "nan"):
        crowd.set_goal(cid, (math.nan, 0, 0))
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "dt_s"):
        crowd.step(math.nan)
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "dt_s"):
        crowd.step(0.0)
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "velocity_ws"):
        crowd.set_velocity(cid, (math.inf, 0, 0), 0.0)
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "waypoints_ws[1]"):
        crowd.set_path(cid, [(1, 0, 0), (2, math.nan, 0)])
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "position_ws"):
        crowd.spawn(spider, tripod, position_ws=(0, math.nan, 0))
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "vertex"):
        positions = np.array([[0, 0, 0], [1, math.nan, 0], [0, 0, 1]], dtype=np.float32)
        tarsus.World.from_triangles(positions, np.array([[0, 2, 1]]))


def test_bad_files_and_text(tmp_path):
    with raises("TARSUS_ERROR_BAD_FILE", "bad_creature.json", "segments[0].length"):
        tarsus.Creature.load(BAD_CREATURE)
    with raises("TARSUS_ERROR_NOT_FOUND", "unicorn"):
        tarsus.Creature.load("unicorn")
    with raises("TARSUS_ERROR_BAD_FILE", "nowhere.json"):
        tarsus.Gait.load(str(tmp_path / "nowhere.json"))
    with raises("TARSUS_ERROR_BAD_FILE", "typed.json", "duty_factor_slow"):
        tarsus.Gait.parse('{"pattern": "tripod", "duty_factor_slow": "high"}', "typed.json")
    with raises("TARSUS_ERROR_BAD_FILE", "text.json"):
        tarsus.Creature.parse('{"legs": [', "text.json")
    with raises("TARSUS_ERROR_BAD_FILE", "missing.obj"):
        tarsus.World.load(str(tmp_path / "missing.obj"))


def test_bad_descriptions(scene):
    world, spider, tripod, crowd, cid = scene
    d = spider.to_dict()
    d["legs"][0]["segments"][1]["length_m"] = -2.0
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "legs[0].segments[1].length"):
        tarsus.Creature.from_dict(d)
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "duty_factor_slow"):
        tripod.replace(duty_factor_slow=1.5)
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "kind", "moon"):
        tarsus.World.generate("moon")
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "ik_iterations"):
        tarsus.Crowd(world, ik_iterations=0)
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "radius_m"):
        world.add_obstacle(shape="sphere", radius_m=-1.0)
    static = world.add_obstacle(shape="box", position_ws=(5, 0, 0))
    with raises("TARSUS_ERROR_INVALID_ARGUMENT", "static"):
        world.move_obstacle(static, (5, 1, 0))
    with raises("TARSUS_ERROR_UNKNOWN_ID", "99"):
        world.move_obstacle(99, (0, 0, 0))
    with raises("TARSUS_ERROR_UNKNOWN_ID", "4242"):
        crowd.set_goal(4242, (1, 0, 0))


def test_wrong_python_arguments(scene):
    world, spider, tripod, crowd, cid = scene
    with pytest.raises(TypeError, match="colour"):
        world.add_obstacle(shape="box", colour=3)
    with pytest.raises(TypeError, match="seeds"):
        tarsus.Crowd(world, seeds=3)
    with pytest.raises(ValueError, match="shape"):
        world.add_obstacle(shape="cube")
    with pytest.raises(ValueError, match="goal_ws"):
        crowd.set_goal(cid, (1, 2))
    with pytest.raises(ValueError, match="positions"):
        tarsus.World.from_triangles(np.zeros((4, 2)), np.zeros((1, 3)))
    with pytest.raises(TypeError, match="stride_scale"):
        tripod.replace(stride_scale="long")
    ant = crowd.spawn(tarsus.Creature.load("ant"), tarsus.Gait.load("tripod"), position_ws=(2, 0, 2))
    with pytest.raises(ValueError, match="out"):  # an ant's pose arrays for a spider
        crowd.pose(cid, out=crowd.pose(ant))


def test_the_crowd_still_walks_after_the_bad_calls(scene):
    world, spider, tripod, crowd, cid = scene
    for call in (lambda: crowd.set_goal(cid, (math.nan, 0, 0)), lambda: crowd.step(-1.0),
                 lambda: crowd.spawn(None, tripod), lambda: crowd.set_gait(cid, None)):
        with pytest.raises(tarsus.Error):
            call()
    assert len(crowd) == 1
    crowd.set_goal(cid, (1.0, 0.0, 0.0))
    crowd.step(1 / 60, frames=120)
    m = crowd.metrics()
    assert m.nan_count == 0 and m.steps_taken > 0
    assert crowd.state(cid)["position_ws"][0] > 0.1
