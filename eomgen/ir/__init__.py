"""Intermediate form (inputs, outputs, straight-line assignments) and lowering into it."""

from .lower import lower, lower_all
from .routine import Argument, OpCount, Output, Routine, count_ops

__all__ = ["lower", "lower_all", "Argument", "OpCount", "Output", "Routine", "count_ops"]
