"""The Christoffel Coriolis matrix without differentiating M.

For a body with COM Jacobian J_v, angular Jacobian J_ω, mass m and world inertia I about its COM,
the Christoffel-consistent factor is  C = m J_vᵀ J̇_v + J_ωᵀ (I J̇_ω + B(ω) J_ω)  with
B(ω) = ½[S(ω) I − I S(ω) − S(I ω)]  (Echeandia & Wensing 2021, specialised to the COM frame);
summing over bodies gives C_ij = Σ_k ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k exactly, so
Ṁ − 2C is skew-symmetric. All quantities are in world coordinates; J̇ columns come from
ż_j = ω_j × z_j and the velocities of the joint origins and COMs.
"""

from __future__ import annotations

import sympy as sp

from ..robot.model import RobotModel
from . import linalg as la
from .kinematics import Kinematics
from .program import Program


def coriolis_matrix(P: Program, model: RobotModel, kin: Kinematics, qd):
    n = model.dof
    world = kin.world
    z = [kin.world_axis(i) for i in range(n)]
    omega, v_origin = [None] * n, [None] * n
    zero = [sp.S.Zero] * 3
    for i, b in enumerate(model.bodies):
        w_par = omega[b.parent] if b.parent >= 0 else zero
        v_par = v_origin[b.parent] if b.parent >= 0 else zero
        o_par = world[b.parent][1] if b.parent >= 0 else zero
        v = la.add(v_par, la.cross(w_par, la.sub(world[i][1], o_par)))
        if kin.is_prismatic(i):
            v = la.add(v, la.scale(qd[i], z[i]))
            omega[i] = w_par
        else:
            omega[i] = P.vec(la.add(w_par, la.scale(qd[i], z[i])))
        v_origin[i] = P.vec(v)
    zdot = [P.vec(la.cross(omega[j], z[j])) for j in range(n)]

    C = [[sp.S.Zero] * n for _ in range(n)]
    for i, b in enumerate(model.bodies):
        R, o = world[i]
        m = b.inertial.mass
        com = P.vec(la.add(o, la.matvec(R, la.tolist(b.inertial.com))))
        v_com = P.vec(la.add(v_origin[i], la.cross(omega[i], la.sub(com, o))))
        RI = P.mat(la.matmul(R, la.tolist(b.inertial.inertia)))
        Iw = [[None] * 3 for _ in range(3)]
        for r in range(3):
            for k in range(r, 3):
                Iw[r][k] = Iw[k][r] = P.let(la.dot(RI[r], R[k]))
        w = omega[i]
        Iw_w = P.vec(la.matvec(Iw, w))
        chain = model.chain(i)
        Jv, Jvd, rev = {}, {}, {}
        for j in chain:
            if kin.is_prismatic(j):
                Jv[j], Jvd[j] = z[j], zdot[j]
            else:
                r_j = P.vec(la.sub(com, world[j][1]))
                Jv[j] = P.vec(la.cross(z[j], r_j))
                Jvd[j] = P.vec(la.add(la.cross(zdot[j], r_j), la.cross(z[j], la.sub(v_com, v_origin[j]))))
                # I ż_j + B(ω) z_j
                Bz = la.scale(
                    sp.Rational(1, 2),
                    la.sub(la.sub(la.cross(w, la.matvec(Iw, z[j])), la.matvec(Iw, la.cross(w, z[j]))), la.cross(Iw_w, z[j])),
                )
                rev[j] = P.vec(la.add(la.matvec(Iw, zdot[j]), Bz))
        for j in chain:
            for k in chain:
                term = m * la.dot(Jv[j], Jvd[k]) if m != 0 else sp.S.Zero
                if j in rev and k in rev:
                    term += la.dot(z[j], rev[k])
                if term != 0:
                    C[j][k] = C[j][k] + P.let(term)
    return [[P.let(C[r][c]) for c in range(n)] for r in range(n)]
