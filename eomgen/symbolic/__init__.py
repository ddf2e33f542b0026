"""Symbolic derivation of kinematics and dynamics (recursive Newton–Euler, explicit Lagrange).

The entry point is :class:`eomgen.symbolic.derive.Equations`; users reach it through :func:`eomgen.derive`.
"""
