"""The passivity-based control torque M(q) a + C(q, q̇) v + g(q) by one modified Newton–Euler pass.

The term of the Slotine–Li / passivity-based and adaptive controllers (Kurdila & Ben-Tzvi, *Dynamics and
Control of Robotic Systems*, §6.8, eq. 6.39), with eomgen's *Christoffel* C, computed in O(n) without
forming M or C. Spatial vectors in body coordinates (angular part first), as in :mod:`.coriolis`:

    V_i = X_i V_p + S_i q̇_i,    N_i = X_i N_p + S_i v_i / 2,
    A_i = X_i A_p + S_i a_i + V_i × S_i v_i,              A_base = (0, −g),
    F_i = I_i (A_i − V_i × N_i) + V_i ×* (I_i N_i) + N_i ×* (I_i V_i),
    τ_i = S_iᵀ Σ_{k in subtree(i)} X_kᵀ F_k.

Why this is the Christoffel C. Each body contributes J_iᵀ (I_i J̇_i + B_i J_i) to C, with the body Jacobian
J_i (J_i q̇ = V_i), J̇_i q̇ its rate (Ṡ_j = V_j × S_j, so A_i = J_i a + J̇_i v), and
B_i = ½ (V_i ×* I_i − I_i V_i × + (I_i V_i) ×̄*): the Christoffel-consistent body factorisation of
Echeandia & Wensing 2021 (arXiv 2010.01033), the same one :mod:`.coriolis` sums column by column. So
B_i (J_i v) = ½ (V ×* I ν − I (V × ν) + ν ×* (I V)) with ν = J_i v = 2 N_i, which is the bracket above.
The plain Niemeyer–Slotine pass uses V ×* (I ν) instead: a C with Ṁ − 2C skew too, but in general not the
Christoffel one (the extra terms are −½ I (V × ν) + ½ (ν ×* I V − V ×* I ν)). With v = q̇ the pass is the RNEA.
"""

from __future__ import annotations

import sympy as sp

from ..robot.model import RobotModel
from . import linalg as la
from . import spatial as sv
from .kinematics import Kinematics
from .program import Program

HALF = sp.Rational(1, 2)


def _force_cross(V, F):
    """V ×* F for a motion V = (ω, u) and a force F = (n, f): (ω × n + u × f, ω × f)."""
    (w, u), (n, f) = V, F
    return sv.add(sv.cross(w, n), sv.cross(u, f)), sv.cross(w, f)


def passivity_rnea(P: Program, model: RobotModel, kin: Kinematics, qd, v, a, inertials):
    """M(q) a + C(q, q̇) v + g(q) of the rigid bodies (no drives) as a list of expressions in ``P``'s
    temporaries; ``inertials``: the (m, h, I_o) of :func:`.newton_euler.origin_inertials`."""
    n = model.dof
    zero = sv.ZERO
    g_base = [-x for x in model.gravity]
    V, N, A, F = [None] * n, [None] * n, [None] * n, [None] * n
    for i, b in enumerate(model.bodies):
        R, p = kin.rel[i]
        if b.parent >= 0:
            w, u = sv.motion_to_child(R, p, *V[b.parent])
            eta, nu = sv.motion_to_child(R, p, *N[b.parent])
            aw, av = sv.motion_to_child(R, p, *A[b.parent])
        else:
            w, u, eta, nu = zero, zero, zero, zero
            aw, av = sv.motion_to_child(R, p, zero, g_base)
        S = Sw, Sv = kin.subspace(i)
        w = P.vec(sv.dense(sv.add(w, sv.scale(qd[i], Sw))))
        u = P.vec(sv.dense(sv.add(u, sv.scale(qd[i], Sv))))
        eta = P.vec(sv.dense(sv.add(eta, sv.scale(HALF * v[i], Sw))))
        nu = P.vec(sv.dense(sv.add(nu, sv.scale(HALF * v[i], Sv))))
        cw, cv = sv.motion_cross((w, u), S)
        aw = P.vec(sv.dense(sv.add(aw, sv.scale(a[i], Sw), sv.scale(v[i], cw))))
        av = P.vec(sv.dense(sv.add(av, sv.scale(a[i], Sv), sv.scale(v[i], cv))))
        V[i], N[i], A[i] = (w, u), (eta, nu), (aw, av)
        m, h, I = inertials[i]
        dw, dv = sv.motion_cross((w, u), (eta, nu))  # V × N
        IB = sv.inertia_apply(m, h, I, la.sub(aw, dw), la.sub(av, dv))
        IV = tuple(P.vec(x) for x in sv.inertia_apply(m, h, I, w, u))
        IN = tuple(P.vec(x) for x in sv.inertia_apply(m, h, I, eta, nu))
        c1, c2 = _force_cross((w, u), IN), _force_cross((eta, nu), IV)
        F[i] = (P.vec(la.add(IB[0], c1[0], c2[0])), P.vec(la.add(IB[1], c1[1], c2[1])))
    tau = [None] * n
    for i in reversed(range(n)):
        b = model.bodies[i]
        tau[i] = P.let(sv.pair(kin.subspace(i), F[i]))
        if b.parent >= 0:
            R, p = kin.rel[i]
            nf, ff = sv.force_to_parent(P, R, p, *F[i])
            par = F[b.parent]
            F[b.parent] = (P.vec(la.add(par[0], nf)), P.vec(la.add(par[1], ff)))
    return tau
