"""The MATLAB/Octave target: one batched function file per routine plus ``<name>_parameters.m``, printed from
``templates/octave/``."""

from .target import OctaveTarget

TARGET = OctaveTarget()
