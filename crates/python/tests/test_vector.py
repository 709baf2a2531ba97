"""The vector env equals N single envs stepped the same way, autoreset included."""
import numpy as np
import pytest

import skillchain
from conftest import POOL


def singles_like_vector(make, n, seed, actions):
    envs = [make() for _ in range(n)]
    obs = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(envs)])
    ended = [False] * n
    rows = [obs]
    for a in actions:
        step = []
        for i, e in enumerate(envs):
            if ended[i]:
                o, _ = e.reset()
                step.append((o, 0.0, False, False))
                ended[i] = False
            else:
                o, r, term, trunc, _ = e.step(a[i])
                ended[i] = term or trunc
                step.append((o, r, term, trunc))
        rows.append(step)
    return rows


@pytest.mark.parametrize("stage,horizon", [(None, 6), ("pull", None)])
def test_vector_env_equals_single_envs(stage, horizon):
    n, seed = 3, 40
    kwargs = dict(horizon=horizon) if stage is None else dict(pool_size=POOL)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (15, n, 8)).astype(np.float32)
    vec = skillchain.VectorEnv("door", stage, num_envs=n, **kwargs)
    obs, _ = vec.reset(seed=seed)
    expected = singles_like_vector(lambda: skillchain.make("door", stage=stage, **kwargs), n, seed, actions)
    np.testing.assert_array_equal(obs, expected[0])
    resets = 0
    for a, want in zip(actions, expected[1:]):
        obs, rew, term, trunc, info = vec.step(a)
        np.testing.assert_array_equal(obs, np.stack([w[0] for w in want]))
        np.testing.assert_array_equal(rew, [w[1] for w in want])
        np.testing.assert_array_equal(term, [w[2] for w in want])
        np.testing.assert_array_equal(trunc, [w[3] for w in want])
        resets += sum(1 for w in want if w[1:] == (0.0, False, False))
    if stage is None:
        assert resets >= n, "the horizon of 6 must have sent every env through an autoreset"


def test_vector_env_spaces_and_bad_actions():
    vec = skillchain.VectorEnv("door", "reach", num_envs=2)
    assert vec.observation_space.shape == (2, 46) and vec.action_space.shape == (2, 8)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 8\)"):
        vec.step(np.zeros((3, 8), np.float32))
    bad = np.zeros((2, 8), np.float32)
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"env 1: action\[2\] is NaN"):
        vec.step(bad)
    with pytest.raises(ValueError, match="num_envs"):
        skillchain.VectorEnv("door", "reach", num_envs=0)
