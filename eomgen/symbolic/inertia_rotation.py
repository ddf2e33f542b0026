"""R A Rᵀ of a symmetric 3x3 A carried through joint i, skipping the joint rotation when A is symmetric
about the joint axis.

R = R0 · Rot(axis, q). When A is invariant under rotations about a coordinate joint axis (A_uu = A_vv,
A_uv = A_uw = A_vw = 0 for the two other axes u, v: e.g. a wrist link with I_xx = I_yy and its centre of
mass on the axis), Rot A Rotᵀ = A, so R A Rᵀ = R0 A R0ᵀ: no sin/cos of q and no products with them
(sympy alone cannot see this, since it would need c² + s² = 1). Otherwise the plain product.
"""

from __future__ import annotations

import sympy as sp

from . import linalg as la

_OTHERS = {0: (1, 2), 1: (2, 0), 2: (0, 1)}


def axis_index(b):
    """Index (0, 1, 2) of body b's joint axis when it is a coordinate axis, else None."""
    axis = [sp.sympify(x) for x in la.tolist(b.joint.axis)]
    nz = [k for k, x in enumerate(axis) if x != 0]
    return nz[0] if len(nz) == 1 else None


def axisymmetric(b, A) -> bool:
    """True if A is unchanged by rotations about body b's joint axis, which its motion rotates about and
    which is a coordinate axis (False for a joint whose motion does not rotate: nothing to skip)."""
    if b.joint.motion.rotation_axis is None:
        return False
    a = axis_index(b)
    if a is None:
        return False
    u, v = _OTHERS[a]
    return sp.sympify(A[u][u] - A[v][v]) == 0 and all(sp.sympify(A[x][y]) == 0 for x, y in ((u, v), (u, a), (v, a)))


def rotated_symmetric(P, kin, i, A, shortcut=True):
    """R_i A R_iᵀ (nested lists, symmetric, entries not yet temporaries) with R_i = kin.rel[i][0];
    ``shortcut=False`` always multiplies (the algorithms' ``axisymmetric`` option)."""
    b = kin.model.bodies[i]
    if shortcut and axisymmetric(b, A):
        R0 = la.tolist(b.joint.origin.R)
        return la.matmul(R0, la.matmul(A, la.transpose(R0)))
    R = kin.rel[i][0]
    RA = P.mat(la.matmul(R, A))
    return [[la.dot(RA[r], R[k]) for k in range(3)] for r in range(3)]


def tip_frame(kin, i, inertial, shortcut=True):
    """(R, p) to carry body i's wrench and motion with: the joint frame before the joint rotation (R0, p)
    when body i is a tip (no children) whose inertia about its origin (m, h, I_o) is symmetric about the
    coordinate axis its joint rotates about (h on the axis) — its dynamics are the same in that frame and
    need no sin/cos of q_i — else the body frame ``kin.rel[i]``. ``shortcut=False``: always the body frame."""
    model = kin.model
    b = model.bodies[i]
    if not shortcut or any(c.parent == i for c in model.bodies) or not axisymmetric(b, inertial[2]):
        return kin.rel[i]
    a = axis_index(b)
    if any(sp.sympify(inertial[1][k]) != 0 for k in range(3) if k != a):
        return kin.rel[i]
    return la.tolist(b.joint.origin.R), kin.rel[i][1]
