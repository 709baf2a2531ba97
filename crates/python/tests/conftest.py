import os

import pytest

import skillchain

# Stage envs after the first build their start states by running the shipped earlier stages; a few
# states keep the suite fast.
POOL = 2


def shipped(task: str, recipe: str = "paper") -> bool:
    return os.path.isdir(os.path.join(skillchain.repo_root(), "policies", task, recipe))


@pytest.fixture
def door_reach():
    return skillchain.make("door", stage="reach")
