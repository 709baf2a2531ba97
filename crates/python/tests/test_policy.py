"""Shipped policies from Python: the documented tensors, and the actions the Rust eval takes."""
import numpy as np
import pytest
from safetensors.numpy import load_file

import skillchain


def numpy_actor(path, obs):
    tensors = load_file(path)
    layers = sorted({int(k.split(".")[1][len("layer"):]) for k in tensors})
    x = obs.astype(np.float32)
    for l in layers:
        x = x @ tensors[f"actor.layer{l}.weight"] + tensors[f"actor.layer{l}.bias"]
        if l != layers[-1]:
            x = np.maximum(x, 0.0)
    return np.tanh(x[..., : x.shape[-1] // 2])


@pytest.mark.parametrize("task,stage", [("door", "reach"), ("nut-round", "assemble")])
def test_actions_equal_the_documented_numpy_forward_pass(task, stage):
    path = skillchain.shipped_policy(task, stage)
    policy = skillchain.load_policy(path)
    obs = np.random.default_rng(1).normal(0, 1, (16, policy.obs_dim)).astype(np.float32)
    want = numpy_actor(path, obs)
    got = policy.act(obs)
    np.testing.assert_allclose(got[:, : policy.act_dim], want, atol=2e-5)
    assert got.shape == (16, 8)
    np.testing.assert_array_equal(policy.act(obs[3]), got[3])


def test_the_shipped_door_reach_reaches_from_python_as_in_the_eval():
    # The Rust eval: the shipped door reach succeeds in 100 % of 4 x 500 episodes.
    env = skillchain.make("door", stage="reach")
    policy = skillchain.load_policy(skillchain.shipped_policy("door", "reach"))
    successes = 0
    for episode in range(10):
        obs, _ = env.reset(seed=1000 + episode)
        while True:
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            if terminated or truncated:
                break
        successes += info["success"]
    assert successes == 10


def test_stochastic_actions_follow_the_seed_and_differ_from_the_mean():
    path = skillchain.shipped_policy("door", "reach")
    obs = np.zeros(46, np.float32)
    a, b = skillchain.load_policy(path, seed=4), skillchain.load_policy(path, seed=4)
    np.testing.assert_array_equal(a.act(obs, deterministic=False), b.act(obs, deterministic=False))
    assert not np.array_equal(a.act(obs, deterministic=False), a.act(obs))


def test_bad_policy_inputs_raise(tmp_path):
    with pytest.raises(FileNotFoundError, match="no policy"):
        skillchain.load_policy(str(tmp_path / "missing.safetensors"))
    broken = tmp_path / "policy.safetensors"
    broken.write_bytes(b"not a safetensors file")
    with pytest.raises(ValueError):
        skillchain.load_policy(str(broken))
    policy = skillchain.load_policy(skillchain.shipped_policy("door", "reach"))
    with pytest.raises(ValueError, match="46 entries"):
        policy.act(np.zeros(5, np.float32))
    with pytest.raises(ValueError, match="finite"):
        policy.act(np.full(46, np.inf, np.float32))
