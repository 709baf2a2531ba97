"""`SkillchainEnv`: one learned stage of a recipe, or the whole task, as a `gymnasium.Env`."""
from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np

from ._loader import native as _native


class SkillchainEnv(gym.Env):
    """A skillchain environment (Gymnasium 1.x API).

    With `stage`, the stage's env: the Table-1 observation, actions in [-1, 1]^8 (seven joint torques and
    the gripper; a stage that holds the gripper open or closed overrides that channel), the stage's
    task-specific reward (plus the recipe's energy term and success bonus), `terminated` on success or a
    lost object, `truncated` at the stage's horizon. It resets from `pool_size` start states that the
    recipe's shipped earlier stages hand over (Remark 1), built once at construction from fresh resets of
    seed `pool_seed`.

    Without `stage`, the whole task from fresh resets, `truncated` after `horizon` steps (default 500).
    `reward="staged"` (default) gives the end-to-end recipe's staged dense reward (robosuite-style terms,
    `recipes/<task>/end-to-end.toml`), with `info["success"]` at the paper's final criterion and episodes
    that run on after success, as that recipe trains; `reward="sparse"` gives 1 on the step the chain's
    final success holds, which terminates. `reward` is ignored for a stage env.

    `policies` replaces the shipped policies directory (a run directory from `skillchain train`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, task: str, stage: Optional[str] = None, recipe: str = "paper", seed: Optional[int] = None,
                 render_mode: Optional[str] = None, policies: Optional[str] = None, pool_size: Optional[int] = None,
                 pool_seed: int = 0, horizon: Optional[int] = None, width: int = 480, height: int = 360,
                 camera: str = "front", reward: str = "staged"):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self._env = _native.Env(task, stage, recipe, policies, pool_size, pool_seed, horizon, reward)
        self.task, self.stage, self.recipe = task, stage, recipe
        self.render_mode = render_mode
        self._render_args = (width, height, camera)
        self._renderer = None
        self._first_seed = seed
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self._env.control_dt)}
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(self._env.obs_dim,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(self._env.action_dim,), dtype=np.float32)

    @property
    def pool_len(self) -> int:
        """Start states the stage resets from (0: fresh resets)."""
        return self._env.pool_len

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is None and self._first_seed is not None:
            seed, self._first_seed = self._first_seed, None
        if seed is not None and not (isinstance(seed, (int, np.integer)) and 0 <= int(seed) < 2**64):
            raise ValueError(f"seed must be an integer in [0, 2**64), got {seed!r}")
        super().reset(seed=None if seed is None else int(seed))
        return self._env.reset(None if seed is None else int(seed))

    def step(self, action) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float32)
        if a.shape != (8,):
            raise ValueError(f"action must have shape (8,), got {a.shape}")
        return self._env.step(np.ascontiguousarray(a))

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            width, height, camera = self._render_args
            self._renderer = _native.Renderer(self._env, width, height, camera)
        return self._renderer.render(self._env)

    def close(self):
        self._renderer = None


def make(task: str, stage: Optional[str] = None, recipe: str = "paper", seed: Optional[int] = None,
         render_mode: Optional[str] = None, **kwargs) -> SkillchainEnv:
    """A stage env (`stage` given) or the whole task; `seed` seeds the first `reset()`. Other keywords go to
    `SkillchainEnv` (policies, pool_size, pool_seed, horizon, width, height, camera, reward)."""
    return SkillchainEnv(task, stage=stage, recipe=recipe, seed=seed, render_mode=render_mode, **kwargs)
