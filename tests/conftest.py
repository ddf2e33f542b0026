"""Shared fixtures: the shipped robots, cached derivations and generated NumPy modules; external tools."""

from __future__ import annotations

import functools
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

# pytest-xdist already keeps every core busy: derive and lower in the test process itself (no worker pool per
# test; tests/test_speed.py checks the parallel path gives the same routines).
os.environ.setdefault("EOMGEN_JOBS", "1")
ROBOT_FILES = sorted((ROOT / "robots").glob("*.yaml"))

# How to install the external tools some tests need (Debian; .ci/run installs the cross compiler and QEMU).
ARM_GCC_INSTALL = "apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi"
QEMU_INSTALL = "apt-get install qemu-system-arm"
MAKE_INSTALL = "apt-get install make"


def require_tool(name: str, install: str, purpose: str) -> str:
    """The path of the program ``name``; when it is not on PATH the calling test skips, saying how to install it
    (``install``, a Debian command) and what for, except under ``CI=true`` (continuous integration), where it fails instead."""
    path = shutil.which(name)
    if path is None:
        message = f"{name} not found; install it with '{install}' (Debian) to {purpose}"
        if os.environ.get("CI") == "true":
            pytest.fail(f"{message} (CI=true: a missing tool is a failure, not a skip)", pytrace=False)
        pytest.skip(message)
    return path


@functools.lru_cache(maxsize=None)
def shipped_model(name: str):
    from eomgen import load_robot

    return load_robot(ROOT / "robots" / f"{name}.yaml")


@functools.lru_cache(maxsize=None)
def generated_numpy(name: str, numeric: bool = False):
    """(model, module) of a shipped robot's generated NumPy code (parameters symbolic unless numeric)."""
    from eomgen import numpy_module

    model = shipped_model(name)
    return model, numpy_module(model, numeric=numeric)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
