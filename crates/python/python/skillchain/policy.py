"""Shipped actors from Python.

A policy file is plain safetensors (readable with the `safetensors` package). Its tensors are the actor
MLP, `actor.layer{l}.weight` (fan_in x fan_out, float32, so a layer computes `x @ W + b`) and
`actor.layer{l}.bias` (fan_out); hidden layers use ReLU; the last layer outputs `2 * act_dim` values, the
mean and the log-std of a Gaussian. The deterministic action is `tanh(mean)`. The metadata key
`skillchain_policy` holds JSON with obs_dim, act_dim, hidden, the log-std bounds and a SHA-256 of the
tensors.
"""
from __future__ import annotations

import os

import numpy as np

from ._loader import native as _native


class Policy:
    """A trained actor; `act` computes what the Rust eval computes."""

    def __init__(self, path: str, seed: int = 0):
        self._policy = _native.Policy(os.fspath(path), seed)

    obs_dim = property(lambda self: self._policy.obs_dim)
    act_dim = property(lambda self: self._policy.act_dim, doc="8, or 7 for a stage that holds the gripper")
    hidden = property(lambda self: list(self._policy.hidden))
    path = property(lambda self: str(self._policy.path))

    def act(self, obs, deterministic: bool = True) -> np.ndarray:
        """Actions in [-1, 1] for one observation (obs_dim,) or a batch (B, obs_dim); always 8 wide, a held
        gripper channel padded with 0 (the env overrides it)."""
        o = np.asarray(obs, dtype=np.float32)
        single = o.ndim == 1
        if o.ndim not in (1, 2):
            raise ValueError(f"observations must be 1-D or 2-D, got shape {o.shape}")
        out = self._policy.act(np.ascontiguousarray(o.reshape(1, -1) if single else o), deterministic)
        if out.shape[1] < 8:
            out = np.pad(out, ((0, 0), (0, 8 - out.shape[1])))
        return out[0] if single else out


def load_policy(path: str, seed: int = 0) -> Policy:
    """Loads a `policy.safetensors` file or a stage directory holding one."""
    return Policy(path, seed)


def shipped_policy(task: str, stage: str, recipe: str = "paper") -> str:
    """Path of a stage's shipped policy: policies/<task>/<recipe>/<stage>/policy.safetensors."""
    return os.path.join(_native.repo_root(), "policies", task, recipe, stage, "policy.safetensors")
