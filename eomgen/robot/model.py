"""The internal robot model: an immutable serial (tree-ready) chain of bodies.

Each body is moved by one joint. A joint is a fixed transform from its parent body's frame to the joint
frame, followed by a motion along a unit axis expressed in the joint frame (rotation for revolute,
translation for prismatic). The body frame is the joint frame after the motion, and the body's inertial
data are expressed in it. DH tables (standard and modified) and URDF files are only two ways to fill this
model; nothing downstream knows about DH.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

import sympy as sp

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)
DEFAULT_GRAVITY = (0, 0, sp.Rational("-9.81"))  # base coordinates, when a description gives none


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


def rot_x(a) -> Transform:
    c, s = sp.cos(a), sp.sin(a)
    return Transform(sp.ImmutableMatrix([[1, 0, 0], [0, c, -s], [0, s, c]]), sp.ImmutableMatrix([0, 0, 0]))


def rot_y(a) -> Transform:
    c, s = sp.cos(a), sp.sin(a)
    return Transform(sp.ImmutableMatrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]), sp.ImmutableMatrix([0, 0, 0]))


def rot_z(a) -> Transform:
    c, s = sp.cos(a), sp.sin(a)
    return Transform(sp.ImmutableMatrix([[c, -s, 0], [s, c, 0], [0, 0, 1]]), sp.ImmutableMatrix([0, 0, 0]))


def translation(x, y, z) -> Transform:
    return Transform(sp.ImmutableMatrix(sp.eye(3)), sp.ImmutableMatrix([x, y, z]))


def rpy(xyz, angles) -> Transform:
    """URDF origin: translation, then fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = angles
    return translation(*xyz) @ rot_z(y) @ rot_y(p) @ rot_x(r)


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

    ``armature`` is the reflected rotor inertia G² J_m added to M's diagonal (seed 002 Ex. 6.11; for a lead
    screw of pitch c, G = 1/c, Ex. 6.13). Friction τ_f = F_v q̇ + F_c sign(q̇), or F_c tanh(q̇/ε) when the
    smoothing velocity ε > 0 (differentiable, for optimisers); τ_f is part of the inverse dynamics.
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
    """One joint: fixed transform from the parent body frame to the joint frame, then motion along ``axis``."""

    name: str
    type: str
    origin: Transform
    axis: sp.ImmutableMatrix  # unit 3x1, joint frame (= body frame) coordinates
    offset: sp.Expr = sp.S.Zero
    """Constant added to the joint variable before the motion (DH theta for revolute, d for prismatic)."""
    drive: JointDrive = field(default_factory=JointDrive)
    """Actuator (reflected rotor inertia) and friction; zero by default."""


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
        return replace(self, bodies=bodies, gravity=self.gravity.xreplace(mapping), tool=self.tool.xreplace(mapping))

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
