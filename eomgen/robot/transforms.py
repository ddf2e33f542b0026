"""Rigid transforms: the :class:`Transform` type, elementary rotations and translations, and the one
roll-pitch-yaw convention (URDF's fixed axes X, Y, Z) in both directions."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

SNAP = 1e-10
"""cos/sin of a float angle within this of 0 or ±1 are taken as exact (UR5: 1.57079632679 rad)."""


@dataclass(frozen=True)
class Transform:
    """A rigid transform: rotation ``R`` (3x3, columns = child axes in parent coordinates), offset ``p``."""

    R: sp.ImmutableMatrix
    p: sp.ImmutableMatrix

    @staticmethod
    def identity() -> "Transform":
        return Transform(sp.ImmutableMatrix(sp.eye(3)), sp.ImmutableMatrix(sp.zeros(3, 1)))

    def __matmul__(self, other: "Transform") -> "Transform":
        return Transform(
            sp.ImmutableMatrix(self.R * other.R), sp.ImmutableMatrix(self.R * other.p + self.p)
        )

    def matrix(self) -> sp.Matrix:
        """The 4x4 homogeneous matrix."""
        m = sp.eye(4)
        m[:3, :3] = self.R
        m[:3, 3] = self.p
        return m

    def xreplace(self, mapping) -> "Transform":
        return Transform(self.R.xreplace(mapping), self.p.xreplace(mapping))

    def is_identity(self) -> bool:
        return self.R == sp.eye(3) and self.p == sp.zeros(3, 1)

    def inverse(self) -> "Transform":
        """The transform back: x = Rᵀ (x' − p)."""
        return Transform(sp.ImmutableMatrix(self.R.T), sp.ImmutableMatrix(-(self.R.T * self.p)))


def _snapped(v: float):
    """A float cos/sin value; within rounding of 0 or ±1 it becomes exact, so axis-aligned frames stay sparse."""
    for target in (0, 1, -1):
        if abs(v - target) < SNAP:
            return sp.Integer(target)
    return sp.Float(v)


def _cos_sin(a):
    """(cos a, sin a): SymPy functions of a symbolic or exact angle, snapped numbers of a Python float."""
    if isinstance(a, float):
        return _snapped(math.cos(a)), _snapped(math.sin(a))
    return sp.cos(a), sp.sin(a)


def rot_x(a) -> Transform:
    c, s = _cos_sin(a)
    return Transform(sp.ImmutableMatrix([[1, 0, 0], [0, c, -s], [0, s, c]]), sp.ImmutableMatrix([0, 0, 0]))


def rot_y(a) -> Transform:
    c, s = _cos_sin(a)
    return Transform(sp.ImmutableMatrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]), sp.ImmutableMatrix([0, 0, 0]))


def rot_z(a) -> Transform:
    c, s = _cos_sin(a)
    return Transform(sp.ImmutableMatrix([[c, -s, 0], [s, c, 0], [0, 0, 1]]), sp.ImmutableMatrix([0, 0, 0]))


def translation(x, y, z) -> Transform:
    return Transform(sp.ImmutableMatrix(sp.eye(3)), sp.ImmutableMatrix([x, y, z]))


def rpy(xyz, angles) -> Transform:
    """Translation by ``xyz``, then fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll) (URDF ``<origin>``).

    Angles may be symbolic/exact (DH files) or Python floats (URDF files, see :func:`_cos_sin`)."""
    r, p, y = angles
    return translation(*xyz) @ rot_z(y) @ rot_y(p) @ rot_x(r)


def rpy_from_matrix(R) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll), the inverse of :func:`rpy` for a numeric R;
    at pitch = ±π/2 roll takes all the rotation."""
    R = np.asarray(R, dtype=float)
    sy = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], sy)
    if sy > 1e-12:
        return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])
    return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0
