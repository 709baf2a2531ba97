"""Gymnasium's own checker on every learned stage env and every whole-task env of the paper recipes."""
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import skillchain
from conftest import POOL, shipped

STAGES = [(task, stage) for task in skillchain.tasks() for stage in skillchain.learned_stages(task)]


@pytest.mark.parametrize("task,stage", STAGES, ids=[f"{t}-{s}" for t, s in STAGES])
def test_stage_envs_pass_the_gymnasium_checker(task, stage):
    first = stage == skillchain.learned_stages(task)[0]
    if not first and not shipped(task):
        # No shipped paper policies for this task: the env says which policy is missing.
        with pytest.raises(FileNotFoundError, match="policy"):
            skillchain.make(task, stage=stage, pool_size=POOL)
        return
    env = skillchain.make(task, stage=stage, pool_size=POOL)
    assert env.observation_space.shape == ({"door": 46, "stack": 51}.get(task, 57),)
    assert env.action_space.shape == (8,)
    assert env.pool_len == (0 if first else POOL)
    check_env(env, skip_render_check=True)


@pytest.mark.parametrize("task", skillchain.tasks())
def test_whole_task_envs_pass_the_gymnasium_checker(task):
    env = skillchain.make(task)
    check_env(env, skip_render_check=True)


def test_every_env_is_registered_with_gymnasium():
    import gymnasium as gym

    env = gym.make("skillchain/Door-reach-v0")
    assert env.unwrapped.stage == "reach"
    ids = [k for k in gym.registry if k.startswith("skillchain/")]
    assert "skillchain/NutRound-reach-above-v0" in ids and "skillchain/Stack-v0" in ids
    assert len(ids) == len(STAGES) + 4


@pytest.mark.parametrize("task", skillchain.tasks())
def test_whole_task_staged_reward_is_dense_and_sparse_reward_is_zero_before_success(task):
    staged = skillchain.make(task, seed=3)
    sparse = skillchain.make(task, seed=3, reward="sparse")
    staged.reset(), sparse.reset()
    a = np.zeros(8, np.float32)
    r_staged = [staged.step(a)[1] for _ in range(5)]
    r_sparse = [sparse.step(a)[1] for _ in range(5)]
    # robosuite's reaching term alone gives 1 - tanh(10 d) > 0 while the hand is off the handle / object.
    assert all(0.0 < r < 1.0 for r in r_staged), r_staged
    assert r_sparse == [0.0] * 5


def test_whole_task_reward_must_be_staged_or_sparse():
    with pytest.raises(ValueError, match="reward must be 'staged' or 'sparse', got 'dense'"):
        skillchain.make("door", reward="dense")
