"""Gymnasium ids: `skillchain/<Task>-<stage>-v0` for every learned stage of a task's paper recipe, and
`skillchain/<Task>-v0` for the whole task (Door, Stack, NutSquare, NutRound)."""
from __future__ import annotations

from typing import Optional

import gymnasium as gym

from ._loader import native as _native

TASK_IDS = {"door": "Door", "stack": "Stack", "nut-square": "NutSquare", "nut-round": "NutRound"}


def env_id(task: str, stage: Optional[str] = None) -> str:
    """The Gymnasium id of a task's stage (or of the whole task)."""
    name = TASK_IDS[task]
    return f"skillchain/{name}-{stage}-v0" if stage else f"skillchain/{name}-v0"


def register_envs(recipe: str = "paper") -> None:
    """Registers every task's whole-task env and learned stage envs of `recipe`."""
    for task in _native.tasks():
        for stage in [None, *_native.learned_stages(task, recipe)]:
            eid = env_id(task, stage)
            if eid not in gym.registry:
                gym.register(id=eid, entry_point="skillchain.envs:SkillchainEnv", kwargs={"task": task, "stage": stage, "recipe": recipe}, disable_env_checker=False)
