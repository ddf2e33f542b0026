"""Symbolic inverse-dynamics regressors: τ = Y(q, q̇, q̈) π, linear in the inertial and drive parameters.

One outward pass gives each body's velocity ω_i, acceleration ω̇_i and origin acceleration a_i (gravity as a base
acceleration, :func:`.newton_euler.motion_pass`). Body i's wrench about its origin is linear in its ten
body-frame parameters (m, h = m c, I_o): f = m a + ω̇ × h + ω × (ω × h), n = I_o ω̇ + ω × (I_o ω) + h × a, so
its column k is K_i e_k. Joint j (body i or an ancestor of it) carries that wrench's share s_j·(n, f), where
s_j is joint j's motion subspace expressed in body i's frame (carried outward from body j one motion
transform per pair, instead of carrying ten wrench columns inward). Columns in link-frame parameters are
Y_i A_i with A_i of :func:`eomgen.identification.parameters.body_map`; drive columns are q̈_j, q̇_j and
sign(q̇_j) (tanh(q̇_j/ε) with a smoothing velocity). The regressor of the passivity torque M a + C v + g is the
same with the passivity pass's kinematics and wrench columns (:mod:`.passivity`; drives: a_j, q̇_j, sign(q̇_j)).
"""

from __future__ import annotations

import sympy as sp

from ..identification.parameters import INERTIA_INDEX, body_map
from ..robot.model import RobotModel
from . import linalg as la
from . import spatial as sv
from .kinematics import Kinematics
from .newton_euler import motion_pass
from .passivity import passivity_step
from .program import Program


def _unit(k):
    e = [sp.S.Zero] * 3
    e[k] = sp.S.One
    return e


def wrench_columns(P: Program, w, wd, a):
    """The ten (n, f) wrench columns of one body (body frame) in :data:`~.parameters.INERTIAL` order."""
    zero = [sp.S.Zero] * 3
    cols = [(zero, a)]
    for k in range(3):
        e = _unit(k)
        cols.append((la.cross(e, a), la.add(la.cross(wd, e), la.cross(w, la.cross(w, e)))))
    for k in range(4, 10):
        r, c = INERTIA_INDEX[k]
        E = [[sp.S.One if (x, y) in ((r, c), (c, r)) else sp.S.Zero for y in range(3)] for x in range(3)]
        cols.append((la.add(la.matvec(E, wd), la.cross(w, la.matvec(E, w))), zero))
    return [(P.vec(n), P.vec(f)) for n, f in cols]


def _to_child(P: Program, R, p, s):
    """Motion vector s = (ω, v) at the parent's origin, parent axes → at the child's origin, child axes."""
    w, v = s
    if w is None:
        return None, P.vec(la.matTvec(R, v))
    lin = la.cross(w, p) if v is None else la.add(v, la.cross(w, p))
    return P.vec(la.matTvec(R, w)), P.vec(la.matTvec(R, lin))


def passivity_columns(P: Program, w, rho, al, c):
    """The ten (n, f) wrench columns of one body in the passivity pass (:func:`.passivity.passivity_rnea`):
    f = m c + α × h + ρ × (ω × h), n = I_o (α − ω × ρ) + ½ tr(I_o) (ω × ρ) + ρ × (I_o ω) + h × c."""
    zero = [sp.S.Zero] * 3
    wr = P.vec(la.cross(w, rho))
    cols = [(zero, c)]
    for k in range(3):
        e = _unit(k)
        cols.append((la.cross(e, c), la.add(la.cross(al, e), la.cross(rho, la.cross(w, e)))))
    ali = la.sub(al, wr)
    for k in range(4, 10):
        r, col = INERTIA_INDEX[k]
        E = [[sp.S.One if (x, y) in ((r, col), (col, r)) else sp.S.Zero for y in range(3)] for x in range(3)]
        half_trace = sp.Rational(1, 2) if r == col else sp.S.Zero
        cols.append((la.add(la.matvec(E, ali), la.scale(half_trace, wr), la.cross(rho, la.matvec(E, w))), zero))
    return [(P.vec(n), P.vec(f)) for n, f in cols]


def _inverse_dynamics_columns(P, model, kin, qd, qdd, gravity=True):
    w, wd, a = motion_pass(P, model, kin, kin.rel, qd, qdd, gravity)
    return lambda i: wrench_columns(P, w[i], wd[i], a[i])


def _passivity_columns(P, model, kin, qd, v, a):
    n = model.dof
    w, rho, al, c = [None] * n, [None] * n, [None] * n, [None] * n
    for i in range(n):
        passivity_step(P, model, kin, kin.rel, i, w, rho, al, c, qd, v, a)
    return lambda i: passivity_columns(P, w[i], rho[i], al[i], c[i])


def body_regressor(P: Program, model: RobotModel, kin: Kinematics, qd, qdd, gravity=True, maps=None, columns=None):
    """Y[j][i] = the ten columns of body i at joint j (body-frame parameters, or with ``maps`` (one 10 x 10 A_i
    per body) the parameters π_i with body-frame parameters A_i π_i), n x n x 10 nested lists (zeros off the
    chains). ``columns``: body i → its ten wrench columns (default: inverse dynamics at q̇, q̈)."""
    n = model.dof
    columns = columns or _inverse_dynamics_columns(P, model, kin, qd, qdd, gravity)
    Y = [[[sp.S.Zero] * 10 for _ in range(n)] for _ in range(n)]
    subspaces = {}  # (joint j, body i) -> s_j in body i's frame
    for i, b in enumerate(model.bodies):
        subspaces[(i, i)] = kin.subspace(i)
        if b.parent >= 0:
            R, p = kin.rel[i]
            for j in model.chain(b.parent):
                subspaces[(j, i)] = _to_child(P, R, p, subspaces[(j, b.parent)])
        cols = columns(i)
        if maps is not None and maps[i] != sp.eye(10):
            A = maps[i]
            cols = [tuple(P.vec(sv.add(*[sv.scale(A[e, k], cols[e][half]) for e in range(10) if A[e, k] != 0] or [sv.ZERO]))
                          for half in range(2)) for k in range(10)]
        for j in model.chain(i):
            s = subspaces[(j, i)]
            Y[j][i] = [P.let(sv.pair(s, col)) for col in cols]
    return Y


def passivity_body_regressor(P: Program, model: RobotModel, kin: Kinematics, qd, v, a, maps=None):
    """:func:`body_regressor` of the passivity torque M a + C v + g (Christoffel C)."""
    return body_regressor(P, model, kin, qd, a, maps=maps, columns=_passivity_columns(P, model, kin, qd, v, a))


def drive_columns(model: RobotModel, qd, qdd):
    """Per joint the three drive columns' entries on its own row: q̈, q̇, sign(q̇) (or tanh(q̇/ε))."""
    out = []
    for b, v, acc in zip(model.bodies, qd, qdd):
        eps = sp.sympify(b.joint.drive.smoothing)
        out.append([acc, v, sp.tanh(v / eps) if eps != 0 else sp.sign(v)])
    return out


def standard_regressor(P: Program, model: RobotModel, kin: Kinematics, qd, qdd, v=None):
    """Y (n x 13 n nested lists) with τ = Y π in the standard parameters (link-frame inertials, then drives);
    with ``v``, the regressor of the passivity torque M q̈ + C(q, q̇) v + g (``qdd`` standing for a)."""
    n = model.dof
    maps = [body_map(b.frame) for b in model.bodies]
    if v is None:
        Yb = body_regressor(P, model, kin, qd, qdd, maps=maps)
    else:
        Yb = passivity_body_regressor(P, model, kin, qd, v, qdd, maps=maps)
    Y = [[sp.S.Zero] * (13 * n) for _ in range(n)]
    for j in range(n):
        for i in range(n):
            Y[j][10 * i:10 * i + 10] = Yb[j][i]
    for j, cols in enumerate(drive_columns(model, qd, qdd)):
        for k, x in enumerate(cols):
            Y[j][10 * n + 3 * j + k] = x
    return Y
