"""The standard parameter vector π of a robot: what τ = Y(q, q̇, q̈) π is linear in.

Per link i (link 1 first), in Pinocchio's ``Inertia.toDynamicParameters()`` order,
``m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz``: mass, first moment and the rotational inertia about the
**link frame's origin** in link-frame axes (the description's link frame: DH frame i, or the URDF child link
frame; products of inertia are the matrix entries, as URDF's ``ixy``). Then per joint (joint 1 first) its drive,
``Ia, Fv, Fc``: reflected rotor inertia G² J_m (adds Ia q̈), viscous (Fv q̇) and Coulomb friction (Fc sign(q̇), or
Fc tanh(q̇/ε) when the joint's friction has a smoothing velocity ε). Columns 0 … 10n−1 of the regressor are the
links', 10n … 13n−1 the drives'. Names: ``m3, mcx3, mcy3, mcz3, Ixx3, Ixy3, Iyy3, Ixz3, Iyz3, Izz3, Ia3, Fv3, Fc3``.

The derivation works in body frames (:mod:`eomgen.robot.model`); :func:`body_map` is the linear map from a link's
standard parameters to the same body's parameters in its body frame.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from ..robot.model import Inertial, RobotModel
from ..robot.transforms import Transform

INERTIAL = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
"""The ten inertial parameters of one link, in order."""
DRIVE = ("Ia", "Fv", "Fc")
"""The three drive parameters of one joint, in order."""
INERTIA_INDEX = {4: (0, 0), 5: (0, 1), 6: (1, 1), 7: (0, 2), 8: (1, 2), 9: (2, 2)}
"""Position in a link's ten parameters → entry (row, column) of the symmetric 3 x 3 inertia."""
PER_LINK = len(INERTIAL) + len(DRIVE)


def standard_parameter_names(n: int | RobotModel) -> tuple[str, ...]:
    """The 13 n names of π (link parameters of links 1..n, then drive parameters of joints 1..n)."""
    n = n.dof if isinstance(n, RobotModel) else n
    return tuple(f"{p}{i + 1}" for i in range(n) for p in INERTIAL) + tuple(f"{p}{j + 1}" for j in range(n) for p in DRIVE)


def pack(m, h, I) -> list:
    """(m, h, I) → the ten parameters in :data:`INERTIAL` order."""
    return [m, h[0], h[1], h[2], I[0][0], I[0][1], I[1][1], I[0][2], I[1][2], I[2][2]]


def unpack(x) -> tuple:
    """Ten parameters → (m, h, I) with I the full symmetric 3 x 3 list."""
    I = [[None] * 3 for _ in range(3)]
    for k, (r, c) in INERTIA_INDEX.items():
        I[r][c] = I[c][r] = x[k]
    return x[0], list(x[1:4]), I


def _packed(inertial: Inertial) -> list:
    """The ten parameters of an :class:`Inertial` (its m, h, I_o in its frame)."""
    return pack(inertial.mass, list(inertial.first_moment), inertial.inertia_origin.tolist())


@lru_cache(maxsize=256)
def body_map(frame: Transform) -> sp.ImmutableMatrix:
    """The 10 x 10 matrix A with π_body = A π_link for a body whose ``frame`` is its link frame's pose in the body
    frame (x_body = R x_link + p, :attr:`eomgen.robot.model.Body.frame`), so a regressor in body-frame parameters
    times A is the regressor in link-frame ones."""
    if frame.is_identity():
        return sp.ImmutableMatrix(sp.eye(10))
    x = sp.symbols("x0:10")
    m, h, I = unpack(list(x))
    image = _packed(Inertial(m, sp.ImmutableMatrix(h), sp.ImmutableMatrix(I)).transformed(frame))
    return sp.ImmutableMatrix([[sp.expand(e).coeff(x[k]) for k in range(10)] for e in image])


def link_parameters(model: RobotModel, i: int) -> list:
    """The ten standard parameters of link i (0-based) as expressions in the robot's parameters."""
    b = model.bodies[i]
    # body frame → link frame, the inverse of the link frame's pose in the body frame
    return [sp.expand(e) for e in _packed(b.inertial.transformed(b.frame.inverse()))]


def standard_parameter_expressions(model: RobotModel) -> list:
    """π of the robot description (13 n expressions in its symbolic parameters; numbers when it has none)."""
    out = [e for i in range(model.dof) for e in link_parameters(model, i)]
    for b in model.bodies:
        d = b.joint.drive
        out += [sp.sympify(d.armature), sp.sympify(d.viscous), sp.sympify(d.coulomb)]
    return out


def standard_parameter_values(model: RobotModel) -> np.ndarray:
    """π of the robot description at its parameters' defaults, as floats."""
    defaults = model.defaults()
    return np.array([float(sp.sympify(e).xreplace(defaults)) for e in standard_parameter_expressions(model)])
