"""The NumPy target: a vectorised module (single states and batches), printed from ``templates/numpy/``."""

from .target import NumPyTarget

TARGET = NumPyTarget()
