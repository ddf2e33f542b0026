"""Shared fixtures: the shipped robots, cached derivations and generated NumPy modules."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
ROBOT_FILES = sorted((ROOT / "robots").glob("*.yaml"))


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
