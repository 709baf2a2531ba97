"""`VectorEnv`: N copies of a skillchain env stepped in Rust threads (GIL released), a
`gymnasium.vector.VectorEnv` with Gymnasium 1.x's next-step autoreset: after a sub-env's episode ends, its
next `step` resets it (its action ignored) and returns the first observation with reward 0."""
from __future__ import annotations

from typing import Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ._loader import native as _native


class VectorEnv(gym.vector.VectorEnv):
    """`num_envs` copies of `skillchain.make(task, stage, recipe, ...)`; `reset(seed=s)` seeds sub-env i
    with s + i, as Gymnasium's own vector envs do."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, task: str, stage: Optional[str] = None, num_envs: int = 2, recipe: str = "paper",
                 policies: Optional[str] = None, pool_size: Optional[int] = None, pool_seed: int = 0,
                 horizon: Optional[int] = None, reward: str = "staged"):
        self._vec = _native.VectorEnv(task, stage, num_envs, recipe, policies, pool_size, pool_seed, horizon, reward)
        self.num_envs = num_envs
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(self._vec.obs_dim,), dtype=np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, shape=(8,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(self, *, seed: Optional[Union[int, Sequence[Optional[int]]]] = None, options: Optional[dict] = None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} envs")
        if seed is not None:
            self._np_random, _ = gym.utils.seeding.np_random(seeds[0])
        return self._vec.reset(seeds), {}

    def step(self, actions):
        a = np.ascontiguousarray(np.asarray(actions, dtype=np.float32))
        if a.shape != (self.num_envs, 8):
            raise ValueError(f"actions must have shape ({self.num_envs}, 8), got {a.shape}")
        obs, rewards, terminated, truncated, success = self._vec.step(a)
        return obs, rewards, terminated, truncated, {"success": success, "_success": np.ones(self.num_envs, dtype=bool)}
