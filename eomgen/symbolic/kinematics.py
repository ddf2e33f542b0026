"""Symbolic kinematics on the general model: joint transforms, world poses, velocities, Jacobians.

Everything is written into a :class:`Program`, so each rotation entry, position and velocity is one
temporary; sin/cos of every joint angle are created once per program.
"""

from __future__ import annotations

import sympy as sp

from ..robot.model import PRISMATIC, RobotModel
from . import linalg as la
from .program import Program


def axis_rotation(P: Program, axis, angle):
    """Rotation about a unit axis by ``angle`` (Rodrigues), with cos/sin as temporaries."""
    c, s = P.let(sp.cos(angle)), P.let(sp.sin(angle))
    x, y, z = axis
    v = 1 - c
    return [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]


class Kinematics:
    """Relative and world transforms of all bodies at symbolic joint positions ``q``."""

    def __init__(self, P: Program, model: RobotModel, q):
        self.P, self.model, self.q = P, model, list(q)
        self.rel = [self._joint_transform(i) for i in range(model.dof)]
        self._world = None

    def _joint_transform(self, i):
        P = self.P
        b = self.model.bodies[i]
        R0 = la.tolist(b.joint.origin.R)
        p0 = la.tolist(b.joint.origin.p)
        axis = la.tolist(b.joint.axis)
        if b.joint.type == PRISMATIC:
            R = P.mat(R0)
            p = P.vec(la.add(p0, la.scale(self.q[i] + b.joint.offset, la.matvec(R0, axis))))
        else:
            R = P.mat(la.matmul(R0, axis_rotation(P, axis, self.q[i] + b.joint.offset)))
            p = P.vec(p0)
        return R, p

    def axis(self, i):
        return la.tolist(self.model.bodies[i].joint.axis)

    def is_prismatic(self, i):
        return self.model.bodies[i].joint.type == PRISMATIC

    @property
    def world(self):
        """World (R, p) of each body frame."""
        if self._world is None:
            out = []
            for i, b in enumerate(self.model.bodies):
                R, p = self.rel[i]
                if b.parent >= 0:
                    Rp, pp = out[b.parent]
                    R = self.P.mat(la.matmul(Rp, R))
                    p = self.P.vec(la.add(la.matvec(Rp, p), pp))
                out.append((R, p))
            self._world = out
        return self._world

    def world_axis(self, i):
        return self.P.vec(la.matvec(self.world[i][0], self.axis(i)))

    def ee_pose(self):
        R, p = self.world[-1]
        tool = self.model.tool
        Re = self.P.mat(la.matmul(R, la.tolist(tool.R)))
        pe = self.P.vec(la.add(la.matvec(R, la.tolist(tool.p)), p))
        return Re, pe

    def point_jacobian(self, point, body):
        """Geometric Jacobian (rows [linear; angular], 6 x n) of a world point moving with ``body``."""
        n = self.model.dof
        J = [[sp.S.Zero] * n for _ in range(6)]
        for j in self.model.chain(body):
            z = self.world_axis(j)
            if self.is_prismatic(j):
                lin = z
            else:
                lin = self.P.vec(la.cross(z, la.sub(point, self.world[j][1])))
                for r in range(3):
                    J[3 + r][j] = z[r]
            for r in range(3):
                J[r][j] = lin[r]
        return J

    def ee_jacobian(self):
        return self.point_jacobian(self.ee_pose()[1], self.model.dof - 1)
