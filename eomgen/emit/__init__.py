"""Emitters: one intermediate form, one printer + templates per target."""

from . import numpy_target  # noqa: F401  (registers the target)
from . import casadi_target  # noqa: F401  (registers the target)
from . import c_target  # noqa: F401  (registers the target)
from .base import TARGETS, Options, generate, prepare

__all__ = ["TARGETS", "Options", "generate", "prepare"]
