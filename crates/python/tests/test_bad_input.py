"""Bad input raises a Python exception with a clear message; the interpreter survives."""
import numpy as np
import pytest

import skillchain


def test_unknown_task_recipe_and_stage():
    with pytest.raises(ValueError, match="unknown task 'doors'"):
        skillchain.make("doors")
    with pytest.raises(FileNotFoundError, match="no recipe 'fast' for door"):
        skillchain.make("door", recipe="fast")
    with pytest.raises(ValueError, match=r"no stage 'open' \(learned stages: reach, turn, pull\)"):
        skillchain.make("door", stage="open")
    with pytest.raises(ValueError, match="'grasp' of door is scripted"):
        skillchain.make("door", stage="grasp")
    with pytest.raises(ValueError, match="pool_size"):
        skillchain.make("door", stage="pull", pool_size=0)
    with pytest.raises(ValueError, match="render_mode"):
        skillchain.make("door", render_mode="human")


def test_wrong_actions(door_reach):
    with pytest.raises(ValueError, match="reset"):
        door_reach.step(np.zeros(8, np.float32))
    door_reach.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(8,\)"):
        door_reach.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"action\[4\] is NaN"):
        door_reach.step(np.array([0, 0, 0, 0, np.nan, 0, 0, 0]))
    with pytest.raises(ValueError, match="seed"):
        door_reach.reset(seed=-1)
    # The env is still usable after the errors.
    obs, *_ = door_reach.step(np.zeros(8))
    assert np.isfinite(obs).all()


def test_out_of_range_actions_are_clipped_like_the_rust_env(door_reach):
    door_reach.reset(seed=2)
    big = door_reach.step(np.full(8, 5.0))[0]
    door_reach.reset(seed=2)
    np.testing.assert_array_equal(big, door_reach.step(np.ones(8))[0])
