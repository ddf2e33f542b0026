"""The C target: C99 for firmware, double or float, printed from ``templates/c/``; ``build`` compiles it."""

from .target import COptions, CTarget

TARGET = CTarget()
