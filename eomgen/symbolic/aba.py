"""Symbolic O(n) forward dynamics: the articulated-body algorithm written into a :class:`Program`.

This is Featherstone's articulated-body algorithm, which factorises M = U D Uᵀ (Saha's recursive
forward dynamics, seed 000 eqs. 9.38–9.41) without ever forming M: a base-to-tip pass for velocities and
velocity-product terms, a tip-to-base pass for the articulated-body inertias (9.39d) with the pivots
D_i = m̂_i (9.39c) and the bias forces (the U⁻¹ solve, 9.39a–b, 9.40), and a base-to-tip pass for the
accelerations (the U⁻ᵀ solve, 9.41). The velocity and gravity terms are folded into the same passes, so φ
never needs a separate inverse-dynamics call.

Spatial vectors are kept as pairs of 3-vectors in each body's own frame, about the body origin: motion
(ω, v) with v the velocity of the body-fixed point at the origin, force (n, f) with n the moment about the
origin. A symmetric 6 x 6 inertia is three 3 x 3 blocks [[A, B], [Bᵀ, C]], A and C symmetric. Gravity is a
base acceleration −g, as in the recursive Newton–Euler pass.
"""

from __future__ import annotations

import sympy as sp

from ..robot.model import RobotModel
from . import linalg as la
from .kinematics import Kinematics
from .program import Program


def _sym3(P: Program, m):
    """A symmetric 3 x 3 matrix as temporaries (upper triangle computed once)."""
    out = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(r, 3):
            out[r][c] = out[c][r] = P.let(m[r][c])
    return out


def _motion_to_child(P, R, p, w, v):
    """Motion vector of the parent frame expressed in the child frame (R, p: child in parent)."""
    return P.vec(la.matTvec(R, w)), P.vec(la.matTvec(R, la.add(v, la.cross(w, p))))


def _force_to_parent(P, R, p, n, f):
    fp = P.vec(la.matvec(R, f))
    return P.vec(la.add(la.matvec(R, n), la.cross(p, fp))), fp


def _inertia_times(A, B, C, w, v):
    """(n, f) = [[A, B], [Bᵀ, C]] (w, v)."""
    n = la.add(la.matvec(A, w), la.matvec(B, v))
    f = la.add(la.matTvec(B, w), la.matvec(C, v))
    return n, f


def _inertia_to_parent(P, R, p, A, B, C):
    """Xᵀ I X: the articulated inertia of a child expressed in its parent's frame, about the parent origin."""
    RA = la.matmul(R, A)
    A1 = [[la.dot(RA[r], R[c]) for c in range(3)] for r in range(3)]  # R A Rᵀ
    A1 = _sym3(P, A1)
    RB = P.mat(la.matmul(R, B))
    B1 = P.mat([[la.dot(RB[r], R[c]) for c in range(3)] for r in range(3)])  # R B Rᵀ
    RC = la.matmul(R, C)
    C1 = _sym3(P, [[la.dot(RC[r], R[c]) for c in range(3)] for r in range(3)])  # R C Rᵀ
    # Shift the reference point by p (X = [[1, 0], [-p×, 1]]):
    # A' = A - B p× + p× Bᵀ - p× C p×,  B' = B + p× C,  C' = C.
    S = la.skew(p)
    SC = P.mat(la.matmul(S, C1))
    SBt = la.matmul(S, la.transpose(B1))
    SCS = la.matmul(SC, S)
    A2 = _sym3(P, [[A1[r][c] + SBt[r][c] + SBt[c][r] - SCS[r][c] for c in range(3)] for r in range(3)])
    B2 = P.mat([[B1[r][c] + SC[r][c] for c in range(3)] for r in range(3)])
    return A2, B2, C1


def _project_out(kin: Kinematics, i, A, B, C):
    """Exact zeros of I^a = I^A − U Uᵀ/D: I^a S = 0. Used when the joint axis is a coordinate axis e_k
    (every DH joint), where the zeros are whole rows/columns that SymPy cannot see by itself."""
    axis = kin.axis(i)
    if sorted(axis) != [0, 0, 1]:
        return
    k = axis.index(1)
    for r in range(3):
        if kin.is_prismatic(i):  # I^a (0, e_k) = (B[:, k], C[:, k]) = 0
            B[r][k] = C[r][k] = C[k][r] = sp.S.Zero
        else:  # I^a (e_k, 0) = (A[:, k], B[k, :]ᵀ) = 0
            A[r][k] = A[k][r] = B[k][r] = sp.S.Zero


def aba(P: Program, model: RobotModel, kin: Kinematics, qd, tau, inertials, armature=None, bias=None):
    """q̈(q, q̇, τ) as a list of expressions in ``P``'s temporaries.

    ``inertials`` are the per-body (m, h = m c, I_o) of :func:`origin_inertials`. ``armature`` (optional, one
    entry per joint) adds to the diagonal of M (reflected rotor inertia); ``bias`` (optional) is subtracted
    from τ (joint friction), so the result solves (M + diag(armature)) q̈ + C q̇ + g + bias = τ.
    """
    n = model.dof
    zero = [sp.S.Zero] * 3
    V, c, S = [None] * n, [None] * n, [None] * n
    IA, pA = [None] * n, [None] * n
    # ---- pass 1, base to tip: velocities, velocity-product accelerations, rigid-body inertias and bias forces
    for i, b in enumerate(model.bodies):
        R, p = kin.rel[i]
        z = kin.axis(i)
        S[i] = (zero, z) if kin.is_prismatic(i) else (z, zero)
        if b.parent >= 0:
            wp, vp = _motion_to_child(P, R, p, *V[b.parent])
        else:
            wp, vp = zero, zero
        vJ = (la.scale(qd[i], S[i][0]), la.scale(qd[i], S[i][1]))
        w, v = P.vec(la.add(wp, vJ[0])), P.vec(la.add(vp, vJ[1]))
        V[i] = (w, v)
        # c = V × (S q̇): motion cross product (ω, v) × (ω', v') = (ω × ω', ω × v' + v × ω')
        c[i] = (P.vec(la.cross(w, vJ[0])), P.vec(la.add(la.cross(w, vJ[1]), la.cross(v, vJ[0]))))
        m, h, Io = inertials[i]
        A = [list(r) for r in Io]
        B = la.skew(h)
        C = [[m if r == k else sp.S.Zero for k in range(3)] for r in range(3)]
        IA[i] = (A, B, C)
        # p = V ×* I V: force cross product (ω, v) ×* (n, f) = (ω × n + v × f, ω × f)
        nI, fI = _inertia_times(A, B, C, w, v)
        nI, fI = P.vec(nI), P.vec(fI)
        pA[i] = (P.vec(la.add(la.cross(w, nI), la.cross(v, fI))), P.vec(la.cross(w, fI)))
    # ---- pass 2, tip to base: articulated inertias, pivots D_i, the U⁻¹ solve of the bias
    U, Dinv, u = [None] * n, [None] * n, [None] * n
    for i in reversed(range(n)):
        A, B, C = IA[i]
        Sw, Sv = S[i]
        Un, Uf = _inertia_times(A, B, C, Sw, Sv)
        Un, Uf = P.vec(Un), P.vec(Uf)
        U[i] = (Un, Uf)
        D = la.dot(Sw, Un) + la.dot(Sv, Uf)
        if armature is not None:
            D = D + armature[i]
        Dinv[i] = P.let(1 / P.let(D))
        phi = tau[i] - (bias[i] if bias is not None else 0)
        u[i] = P.let(phi - la.dot(Sw, pA[i][0]) - la.dot(Sv, pA[i][1]))
        par = model.bodies[i].parent
        if par < 0:
            continue
        # I^a = I^A - U Uᵀ / D,  p^a = p^A + I^a c + U u / D
        Ud = (P.vec(la.scale(Dinv[i], Un)), P.vec(la.scale(Dinv[i], Uf)))
        Aa = [[A[r][k] - Ud[0][r] * Un[k] for k in range(3)] for r in range(3)]
        Ba = [[B[r][k] - Ud[0][r] * Uf[k] for k in range(3)] for r in range(3)]
        Ca = [[C[r][k] - Ud[1][r] * Uf[k] for k in range(3)] for r in range(3)]
        if armature is None or armature[i] == 0:
            _project_out(kin, i, Aa, Ba, Ca)
        Aa, Ba, Ca = _sym3(P, Aa), P.mat(Ba), _sym3(P, Ca)
        cn, cf = _inertia_times(Aa, Ba, Ca, *c[i])
        pa_n = P.vec(la.add(pA[i][0], cn, la.scale(u[i], Ud[0])))
        pa_f = P.vec(la.add(pA[i][1], cf, la.scale(u[i], Ud[1])))
        R, p = kin.rel[i]
        A2, B2, C2 = _inertia_to_parent(P, R, p, Aa, Ba, Ca)
        Ap, Bp, Cp = IA[par]
        IA[par] = (
            _sym3(P, [[Ap[r][k] + A2[r][k] for k in range(3)] for r in range(3)]),
            P.mat([[Bp[r][k] + B2[r][k] for k in range(3)] for r in range(3)]),
            _sym3(P, [[Cp[r][k] + C2[r][k] for k in range(3)] for r in range(3)]),
        )
        n_par, f_par = _force_to_parent(P, R, p, pa_n, pa_f)
        pA[par] = (P.vec(la.add(pA[par][0], n_par)), P.vec(la.add(pA[par][1], f_par)))
    # ---- pass 3, base to tip: accelerations (the U⁻ᵀ solve)
    acc = [None] * n
    qdd = [None] * n
    a_base = (zero, [-g for g in model.gravity])
    for i, b in enumerate(model.bodies):
        R, p = kin.rel[i]
        ap = acc[b.parent] if b.parent >= 0 else a_base
        aw, av = _motion_to_child(P, R, p, *ap)
        aw, av = P.vec(la.add(aw, c[i][0])), P.vec(la.add(av, c[i][1]))
        Un, Uf = U[i]
        qdd[i] = P.let((u[i] - la.dot(Un, aw) - la.dot(Uf, av)) * Dinv[i])
        Sw, Sv = S[i]
        acc[i] = (P.vec(la.add(aw, la.scale(qdd[i], Sw))), P.vec(la.add(av, la.scale(qdd[i], Sv))))
    return qdd
