"""The same seed gives the same trajectory; another seed another one."""
import numpy as np

import skillchain


def rollout(env, seed, steps=40):
    rng = np.random.default_rng(7)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 8).astype(np.float32))
        out.append(np.append(obs, [reward, terminated, truncated]))
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


def test_same_seed_same_trajectory_across_envs_and_resets():
    a = rollout(skillchain.make("stack", stage="reach"), 11)
    b = rollout(skillchain.make("stack", stage="reach"), 11)
    env = skillchain.make("stack", stage="reach")
    rollout(env, 99)
    c = rollout(env, 11)
    for x, y, z in zip(a, b, c):
        np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(x, z)


def test_another_seed_gives_another_start():
    env = skillchain.make("nut-round", stage="reach-above")
    o1, _ = env.reset(seed=1)
    o2, _ = env.reset(seed=2)
    assert not np.array_equal(o1, o2)


def test_unseeded_resets_continue_the_seeded_stream():
    env = skillchain.make("door", stage="reach")
    env.reset(seed=5)
    second = env.reset()[0]
    env.reset(seed=5)
    np.testing.assert_array_equal(env.reset()[0], second)


def test_make_seed_seeds_the_first_reset():
    o1, _ = skillchain.make("door", stage="reach", seed=3).reset()
    o2, _ = skillchain.make("door", stage="reach").reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
