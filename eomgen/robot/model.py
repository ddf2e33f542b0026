"""The internal robot model: an immutable serial (tree-ready) chain of bodies.

Each body is moved by one joint. A joint is a fixed transform from its parent body's frame to the joint
frame, followed by a motion along a unit axis expressed in the joint frame, defined by the joint's kind
(:mod:`.joints`: revolute, prismatic). The body frame is the joint frame after the motion, and the body's
inertial data are expressed in it. DH tables (standard and modified) and URDF files are only two ways to
fill this model; nothing downstream knows about DH.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Mapping

import sympy as sp

from .joints import JointKind, Units, joint_kind
from .transforms import Transform, rot_x, rot_y, rot_z, rpy, rpy_from_matrix, translation  # noqa: F401 (re-exported)

DEFAULT_GRAVITY = (0, 0, sp.Rational("-9.81"))  # base coordinates, when a description gives none

INERTIA_ENTRIES = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2), "izz": (2, 2)}
"""The six independent entries of a symmetric rotational inertia, by the names robot files use."""
INERTIA_KEYS = tuple(INERTIA_ENTRIES)


def inertia_matrix(v: Mapping) -> sp.ImmutableMatrix:
    """The symmetric 3x3 inertia from its six entries ``v`` (keyed by :data:`INERTIA_KEYS`)."""
    return sp.ImmutableMatrix(
        [[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]], [v["ixz"], v["iyz"], v["izz"]]]
    )


def inertia_problem(I) -> str | None:
    """Why a numeric 3x3 rotational inertia is not physical (None if it is): it must be positive
    semi-definite and each principal moment at most the sum of the other two (triangle inequality)."""
    import numpy as np

    eig = np.linalg.eigvalsh(np.asarray(I, dtype=float))
    tol = 1e-12 * max(1.0, float(np.abs(eig).max()))
    if eig.min() < -tol:
        return f"not physical: principal moments {', '.join(f'{e:.6g}' for e in eig)} include a negative one"
    for k in range(3):
        others = eig.sum() - eig[k]
        if eig[k] > others + tol:
            return (
                f"not physical: principal moment {eig[k]:.6g} exceeds the sum of the other two ({others:.6g}) "
                "(triangle inequality)"
            )
    return None


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass and rotational inertia about the centre of mass, all in the body frame."""

    mass: sp.Expr
    com: sp.ImmutableMatrix  # 3x1
    inertia: sp.ImmutableMatrix  # 3x3, symmetric, about the COM

    def xreplace(self, mapping) -> "Inertial":
        return Inertial(
            sp.sympify(self.mass).xreplace(mapping), self.com.xreplace(mapping), self.inertia.xreplace(mapping)
        )

    def transformed(self, T: Transform) -> "Inertial":
        """The same body's data expressed in a frame F, where T maps the current frame into F."""
        return Inertial(self.mass, sp.ImmutableMatrix(T.R * self.com + T.p), sp.ImmutableMatrix(T.R * self.inertia * T.R.T))


@dataclass(frozen=True)
class JointDrive:
    """Optional actuator and friction data of one joint (all zero: a bare rigid-body joint).

    ``armature`` is the reflected rotor inertia G² J_m added to M's diagonal (Kurdila & Ben-Tzvi, *Dynamics
    and Control of Robotic Systems*, Ex. 6.11; for a lead screw of pitch c, G = 1/c, Ex. 6.13). Friction
    τ_f = F_v q̇ + F_c sign(q̇), or F_c tanh(q̇/ε) when the smoothing velocity ε > 0 (differentiable, for
    optimisers); τ_f is part of the inverse dynamics.
    """

    armature: sp.Expr = sp.S.Zero
    viscous: sp.Expr = sp.S.Zero
    coulomb: sp.Expr = sp.S.Zero
    smoothing: sp.Expr = sp.S.Zero

    def friction(self, qd) -> sp.Expr:
        """τ_f(q̇) as an expression (only sign/tanh functions, so every printer can emit it)."""
        viscous, coulomb, eps = (sp.sympify(x) for x in (self.viscous, self.coulomb, self.smoothing))
        out = viscous * qd
        if coulomb != 0:
            out += coulomb * (sp.tanh(qd / eps) if eps != 0 else sp.sign(qd))
        return out

    def xreplace(self, mapping) -> "JointDrive":
        return JointDrive(*(sp.sympify(x).xreplace(mapping) for x in (self.armature, self.viscous, self.coulomb, self.smoothing)))


@dataclass(frozen=True)
class Joint:
    """One joint: fixed transform from the parent body frame to the joint frame, then motion along ``axis``.

    ``type`` is the name of the joint's kind (``"revolute"``, ``"prismatic"``: :mod:`.joints`); ``kind`` is
    that class, ``motion`` its instance for this joint's axis and offset, ``units`` its units.
    """

    name: str
    type: str
    origin: Transform
    axis: sp.ImmutableMatrix  # unit 3x1, joint frame (= body frame) coordinates
    offset: sp.Expr = sp.S.Zero
    """Constant added to the joint variable before the motion (DH theta for revolute, d for prismatic)."""
    drive: JointDrive = field(default_factory=JointDrive)
    """Actuator (reflected rotor inertia) and friction; zero by default."""

    def __post_init__(self):
        joint_kind(self.type)  # an unknown name fails here, not in the first algorithm

    @property
    def kind(self) -> type[JointKind]:
        return joint_kind(self.type)

    @cached_property
    def motion(self) -> JointKind:
        """The joint's motion (symbolic axis and offset): transform, subspace, capabilities."""
        return self.kind(self.axis, self.offset)

    @property
    def units(self) -> Units:
        return self.kind.units


@dataclass(frozen=True)
class Body:
    """A moving body: its joint, its parent (-1 is the fixed base) and its inertial data (body frame)."""

    name: str
    parent: int
    joint: Joint
    inertial: Inertial
    frame: Transform = field(default_factory=Transform.identity)
    """Transform from the body frame to the description's own link frame (e.g. DH frame i)."""


@dataclass(frozen=True)
class Parameter:
    name: str
    symbol: sp.Symbol
    default: sp.Expr


@dataclass(frozen=True)
class DHRow:
    """One row of the DH table a model was read from, kept for display (``eomgen equations``); no algorithm
    reads it. ``variable`` is the DH parameter the joint variable adds to (``theta`` or ``d``)."""

    convention: str
    variable: str
    a: sp.Expr
    alpha: sp.Expr
    d: sp.Expr
    theta: sp.Expr

    def xreplace(self, mapping) -> "DHRow":
        return replace(self, **{k: sp.sympify(getattr(self, k)).xreplace(mapping) for k in ("a", "alpha", "d", "theta")})


@dataclass(frozen=True)
class RobotModel:
    """An immutable robot: bodies base to tip, gravity in base coordinates, symbolic parameters, tool."""

    name: str
    bodies: tuple[Body, ...]
    gravity: sp.ImmutableMatrix
    parameters: tuple[Parameter, ...] = ()
    tool: Transform = field(default_factory=Transform.identity)
    """Transform from the last body frame to the end-effector frame."""
    source: str = "<memory>"
    source_hash: str = ""
    description: str = ""
    dh: tuple[DHRow, ...] = ()
    """The DH table of the robot file (empty for other descriptions), for display only."""

    @property
    def dof(self) -> int:
        return len(self.bodies)

    @property
    def parameter_symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(p.symbol for p in self.parameters)

    def defaults(self) -> dict[sp.Symbol, sp.Expr]:
        return {p.symbol: p.default for p in self.parameters}

    def xreplace(self, mapping: Mapping) -> "RobotModel":
        bodies = tuple(
            replace(
                b,
                joint=replace(
                    b.joint,
                    origin=b.joint.origin.xreplace(mapping),
                    axis=b.joint.axis.xreplace(mapping),
                    offset=sp.sympify(b.joint.offset).xreplace(mapping),
                    drive=b.joint.drive.xreplace(mapping),
                ),
                inertial=b.inertial.xreplace(mapping),
                frame=b.frame.xreplace(mapping),
            )
            for b in self.bodies
        )
        return replace(self, bodies=bodies, gravity=self.gravity.xreplace(mapping), tool=self.tool.xreplace(mapping),
                       dh=tuple(row.xreplace(mapping) for row in self.dh))

    def numeric(self) -> "RobotModel":
        """The model with every parameter replaced by its default value (``--numeric``)."""
        return replace(self.xreplace(self.defaults()), parameters=())

    def chain(self, i: int) -> list[int]:
        """Indices of the bodies from the base to body ``i`` (inclusive)."""
        out = []
        while i >= 0:
            out.append(i)
            i = self.bodies[i].parent
        return out[::-1]
