"""skillchain from Python: Gymnasium environments of the paper's stages and tasks, a threaded vector env
and the shipped policies.

    import skillchain
    env = skillchain.make("door", stage="reach")            # or gymnasium.make("skillchain/Door-reach-v0")
    obs, info = env.reset(seed=0)
    policy = skillchain.load_policy(skillchain.shipped_policy("door", "reach"))
    obs, reward, terminated, truncated, info = env.step(policy.act(obs))
"""
from __future__ import annotations

from ._loader import native as _native
from .envs import SkillchainEnv, make
from .policy import Policy, load_policy, shipped_policy
from .registration import env_id, register_envs
from .vector import VectorEnv

__all__ = ["SkillchainEnv", "VectorEnv", "Policy", "make", "load_policy", "shipped_policy", "env_id", "register_envs", "tasks", "learned_stages", "repo_root"]


def tasks() -> list[str]:
    """The four tasks, in the paper's order."""
    return list(_native.tasks())


def learned_stages(task: str, recipe: str = "paper") -> list[str]:
    """The learned stages of a task's recipe, in chain order."""
    return list(_native.learned_stages(task, recipe))


def repo_root() -> str:
    """The repository the package was built from (its recipes/ and policies/ are the defaults)."""
    return _native.repo_root()


register_envs()
