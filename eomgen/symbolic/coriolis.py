"""The Christoffel Coriolis matrix without differentiating M.

Default (``recursive``): the CRBA-like recursion of Echeandia & Wensing 2021 (arXiv 2010.01033), run in
body coordinates so that the joint subspaces S_i stay the constant, sparse joint axes. With spatial
motion/force vectors (angular part first), body velocities v_i, Ṡ_i = v_i × S_i, composite inertias IC_i,
composite "inertia rates" İC_i = Σ_k (v_k ×* I_k − I_k v_k ×) and composite momenta hC_i = Σ_k I_k v_k, the
composite Coriolis factor is BC_i = ½(İC_i + hC_i ×̄*) and, for every j on the path from body i to the base,

    C_ji = S_jᵀ (IC_i Ṡ_i + BC_i S_i),      C_ij = Ṡ_jᵀ (IC_i S_i) + S_jᵀ (BC_iᵀ S_i)   (j ≠ i),

the three forces being carried to frame j like the CRBA's. C_ij = Σ_k ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k
exactly, so Ṁ − 2C is skew-symmetric.

``jacobian``: the earlier per-body world-frame formula C = Σ m J_vᵀ J̇_v + J_ωᵀ (I J̇_ω + B(ω) J_ω), kept as
a measured alternative (O(n³), about 3× the operations for a 6-DOF arm).
"""

from __future__ import annotations

import sympy as sp

from ..robot.model import RobotModel
from . import linalg as la
from .inertia_rotation import rotated_symmetric
from .kinematics import Kinematics
from .program import Program

ALGORITHMS = ("recursive", "jacobian")
HALF = sp.Rational(1, 2)


def coriolis_matrix(P: Program, model: RobotModel, kin: Kinematics, qd, algorithm: str = "recursive"):
    if algorithm == "recursive":
        return coriolis_recursive(P, model, kin, qd)
    if algorithm == "jacobian":
        return coriolis_jacobian(P, model, kin, qd)
    raise ValueError(f"unknown Coriolis algorithm {algorithm!r}; expected one of {', '.join(ALGORITHMS)}")


# ------------------------------------------------------------------ spatial helpers (body coordinates)
def _motion_to_child(R, p, w, v):
    """Motion (ω, v_o) of the parent frame, expressed in the child frame (x_parent = R x_child + p)."""
    return la.matTvec(R, w), la.matTvec(R, la.add(v, la.cross(w, p)))


def _force_to_parent(P, R, p, n, f):
    fp = P.vec(la.matvec(R, f))
    return P.vec(la.add(la.matvec(R, n), la.cross(p, fp))), fp


def _inertia_apply(m, h, I, w, v):
    """Spatial inertia (m, h = m c, I about the origin) times motion (ω, v): (I ω + h × v, m v − h × ω)."""
    return la.add(la.matvec(I, w), la.cross(h, v)), la.sub(la.scale(m, v), la.cross(h, w))


def _inertia_to_parent(P, kin, i, m, h, I):
    """(h, I) of an inertia-like quantity of body i expressed about the parent origin in parent coordinates."""
    R, p = kin.rel[i]
    Rh = P.vec(la.matvec(R, h))
    RIRt = rotated_symmetric(P, kin, i, I)
    Sp, Sh = la.skew(p), la.skew(Rh)
    SpSh = la.matmul(Sp, Sh)
    SpSp = la.matmul(Sp, Sp) if m != 0 else None
    out = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r, 3):
            val = RIRt[r][k] - SpSh[r][k] - SpSh[k][r]
            if SpSp is not None:
                val -= m * SpSp[r][k]
            out[r][k] = out[k][r] = val
    return la.add(Rh, la.scale(m, p)), out


def _sym_add(A, B):
    return [[A[r][k] + B[r][k] for k in range(3)] for r in range(3)]


def _sym_let(P, A):
    out = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r, 3):
            out[r][k] = out[k][r] = P.let(A[r][k])
    return out


def coriolis_recursive(P: Program, model: RobotModel, kin: Kinematics, qd):
    """Christoffel C (n x n nested lists) by the body-coordinate Echeandia–Wensing recursion."""
    from .newton_euler import origin_inertials

    n = model.dof
    zero = [sp.S.Zero] * 3
    inertials = origin_inertials(P, model)
    # Half inertias: ½İ and ½ I v come out of them directly (the ½ folds into constants).
    half = []
    for m, h, I in inertials:
        mh = P.let(HALF * m)
        half.append((mh, P.vec(la.scale(HALF, h)), [[P.let(HALF * x) for x in row] for row in I]))

    w, v, S, Sd = [None] * n, [None] * n, [None] * n, [None] * n
    mc, hc, Ic = [], [], []  # composite inertia
    dhc, dIc = [], []  # composite ½ inertia rate
    nc, fc = [], []  # composite ½ momentum
    for i, b in enumerate(model.bodies):
        R, p = kin.rel[i]
        z = kin.axis(i)
        if b.parent >= 0:
            wi, vi = _motion_to_child(R, p, w[b.parent], v[b.parent])
        else:
            wi, vi = zero, zero
        if kin.is_prismatic(i):
            S[i] = (zero, z)
            vi = la.add(vi, la.scale(qd[i], z))
            wi, vi = P.vec(wi), P.vec(vi)
            Sd[i] = (zero, P.vec(la.cross(wi, z)))
        else:
            S[i] = (z, zero)
            wi = la.add(wi, la.scale(qd[i], z))
            wi, vi = P.vec(wi), P.vec(vi)
            Sd[i] = (P.vec(la.cross(wi, z)), P.vec(la.cross(vi, z)))
        w[i], v[i] = wi, vi
        m, h, I = inertials[i]
        mh, hh, Ih = half[i]
        # ½ momentum  ½ I v
        nk, fk = _inertia_apply(mh, hh, Ih, wi, vi)
        nc.append(P.vec(nk))
        fc.append(P.vec(fk))
        # ½ İ = ½(v ×* I − I v ×):  İ_o = Ω I − I Ω − (h vᵀ + v hᵀ) + 2 (v·h) 1,  ḣ = ω × h + m v
        W = la.skew(wi)
        WI = la.matmul(W, Ih)
        vh = la.dot(vi, hh)
        dI = [
            [WI[r][k] + WI[k][r] - hh[r] * vi[k] - vi[r] * hh[k] + (2 * vh if r == k else 0) for k in range(3)]
            for r in range(3)
        ]
        # Ω I − I Ω = Ω I + (Ω I)ᵀ because Iᵀ = I and Ωᵀ = −Ω
        dIc.append(_sym_let(P, dI))
        dhc.append(P.vec(la.add(la.cross(wi, hh), la.scale(mh, vi))))
        mc.append(m)
        hc.append(list(h))
        Ic.append([list(r) for r in I])

    # Backward accumulation of the composites (children before parents: bodies are ordered base → tip).
    for i in reversed(range(n)):
        par = model.bodies[i].parent
        if par < 0:
            continue
        R, p = kin.rel[i]
        h_new, I_new = _inertia_to_parent(P, kin, i, mc[i], hc[i], Ic[i])
        hc[par] = P.vec(la.add(hc[par], h_new))
        Ic[par] = _sym_let(P, _sym_add(Ic[par], I_new))
        mc[par] = P.let(mc[par] + mc[i])
        dh_new, dI_new = _inertia_to_parent(P, kin, i, 0, dhc[i], dIc[i])
        dhc[par] = P.vec(la.add(dhc[par], dh_new))
        dIc[par] = _sym_let(P, _sym_add(dIc[par], dI_new))
        n_new, f_new = _force_to_parent(P, R, p, nc[i], fc[i])
        nc[par] = P.vec(la.add(nc[par], n_new))
        fc[par] = P.vec(la.add(fc[par], f_new))

    def pair(u, force):
        return la.dot(u[0], force[0]) + la.dot(u[1], force[1])

    C = [[sp.S.Zero] * n for _ in range(n)]
    for i in range(n):
        m, h, I = mc[i], hc[i], Ic[i]
        dI, dh = dIc[i], dhc[i]
        Sw, Sv = S[i]
        # a = ½ İC S,  b = ½ S ×* hC,  g = IC Ṡ,  f2 = IC S
        a = (la.add(la.matvec(dI, Sw), la.cross(dh, Sv)), la.cross(Sw, dh))
        b = (la.add(la.cross(Sw, nc[i]), la.cross(Sv, fc[i])), la.cross(Sw, fc[i]))
        g = _inertia_apply(m, h, I, *Sd[i])
        f2 = _inertia_apply(m, h, I, Sw, Sv)
        f1 = (P.vec(la.add(g[0], a[0], b[0])), P.vec(la.add(g[1], a[1], b[1])))
        f3 = (P.vec(la.sub(a[0], b[0])), P.vec(la.sub(a[1], b[1])))
        f2 = (P.vec(f2[0]), P.vec(f2[1]))
        j = i
        while True:
            C[j][i] = P.let(pair(S[j], f1))
            if j != i:
                C[i][j] = P.let(pair(Sd[j], f2) + pair(S[j], f3))
            par = model.bodies[j].parent
            if par < 0:
                break
            R, p = kin.rel[j]
            f1 = _force_to_parent(P, R, p, *f1)
            f2 = _force_to_parent(P, R, p, *f2)
            f3 = _force_to_parent(P, R, p, *f3)
            j = par
    return C


# ------------------------------------------------------------------ per-body world-frame formula
def coriolis_jacobian(P: Program, model: RobotModel, kin: Kinematics, qd):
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
