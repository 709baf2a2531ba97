"""Loads the Rust extension. It finds MuJoCo's library through the path baked in at build time (the
repository's .mujoco/lib); where that is gone, the library of an installed `mujoco` wheel of the same
version is loaded first."""
from __future__ import annotations

import ctypes
import importlib.util
import os

MUJOCO_VERSION = "3.17.0"


def _preload_mujoco_wheel() -> bool:
    spec = importlib.util.find_spec("mujoco")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        lib = os.path.join(folder, f"libmujoco.so.{MUJOCO_VERSION}")
        if os.path.exists(lib):
            ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)
            return True
    return False


try:
    from . import _native as native
except ImportError as first:
    if "libmujoco" not in str(first) or not _preload_mujoco_wheel():
        raise ImportError(f"skillchain's extension could not load ({first}); it needs MuJoCo {MUJOCO_VERSION}'s library: run scripts/setup.sh in the repository, or pip install mujoco=={MUJOCO_VERSION}") from first
    from . import _native as native
