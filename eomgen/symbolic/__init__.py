"""Symbolic derivation of kinematics and dynamics (recursive Newton–Euler, explicit Lagrange)."""

from .derive import METHODS, QUANTITIES, Derivation, derive

__all__ = ["METHODS", "QUANTITIES", "Derivation", "derive"]
