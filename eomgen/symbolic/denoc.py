"""DeNOC dynamics: Saha's decoupled natural orthogonal complements (*Introduction to Robotics*, ch. 9).

Each link's twist is taken at its mass centre, t_i = (ω_i, ċ_i) (Eq. 9.2c), and its uncoupled Newton–Euler
equations are M_i ṫ_i + W_i M_i t_i = w_i with M_i = diag(I_i, m_i 1) about C_i (Eqs. 9.2a-b). The joints
couple the twists as t_i = B_ij t_j + p_i θ̇_i (Eq. 9.4c): B_ij, the twist-propagation matrix, moves a twist
from C_j to C_i (Eq. 9.4d), p_i = (e_i, e_i × d_i) for a revolute and (0, e_i) for a prismatic joint (Eqs.
9.4d, 9.5b). So t = N θ̇ with N = N_l N_d (Eqs. 9.6a-b), and

- the generalized inertia matrix is I = Nᵀ M N = N_dᵀ M̃ N_d, element by element i_ij = p_iᵀ M̃_i B_ij p_j
  (Eq. 9.15b) with the composite M̃_i = M_i + B_{c,i}ᵀ M̃_c B_{c,i} (Eq. 9.11d): :func:`gim`;
- the inverse dynamics is the two-recursion algorithm of Section 9.3 (Eqs. 9.32-9.35): forward, the twists
  and twist rates (gravity as the base's twist rate ρ = (0, −g)); backward, the link wrenches
  w_i = M_i ṫ_i + W_i M_i t_i, w̃_i = w_i + B_{c,i}ᵀ w̃_c and τ_i = p_iᵀ w̃_i: :func:`inverse_dynamics`.

Every vector of body i is written in body i's frame, so B_{i,p} also carries the rotation from the parent's
frame: ω_i = Rᵀω_p, ċ_i = Rᵀċ_p + (Rᵀω_p) × r_i with r_i = C_i − C_p in frame i. The joint subspace comes from
the joint's kind (:mod:`eomgen.robot.joints`), so p_i = (s_ω, s_v + s_ω × d_i) for any kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..robot.model import RobotModel
from . import linalg as la
from .kinematics import Kinematics
from .program import Program


def _dense(v):
    return [sp.S.Zero] * 3 if v is None else list(v)


@dataclass
class DenocLink:
    """The DeNOC data of one link, in its own frame (temporaries of the program)."""

    R: list  # rotation parent frame <- this frame
    r: list  # r_i = C_i - C_parent (parent's mass centre; the base origin for the first link), frame i
    d: list  # d_i = C_i - O_i, frame i
    p: tuple  # joint-motion propagation vector (angular 3-list, linear 3-list)
    mass: sp.Expr
    inertia: list  # 3x3 about C_i, frame i


def links(P: Program, model: RobotModel, kin: Kinematics) -> list[DenocLink]:
    """Per link: rotation from the parent, r_i, d_i, p_i and M_i (Eqs. 9.4b-d, 9.2b), in frame i."""
    out = []
    for i, b in enumerate(model.bodies):
        R, pos = kin.rel[i]
        d = P.vec(la.tolist(b.inertial.com))
        d_par = out[b.parent].d if b.parent >= 0 else [sp.S.Zero] * 3
        r = P.vec(la.add(la.matTvec(R, la.sub(pos, d_par)), d))
        s_w, s_v = kin.subspace(i)
        s_w, s_v = _dense(s_w), _dense(s_v)
        p = (list(s_w), P.vec(la.add(s_v, la.cross(s_w, d))))
        out.append(DenocLink(R, r, d, p, P.let(b.inertial.mass), P.mat(la.tolist(b.inertial.inertia))))
    return out


# ------------------------------------------------------------------ 6-vectors as (angular, linear) pairs
def twist_to_child(link: DenocLink, w, v):
    """B_{i,p} t_p: the parent's twist (ω_p, ċ_p) in its frame → at C_i, in frame i (Eq. 9.4d)."""
    wi = la.matTvec(link.R, w)
    return wi, la.add(la.matTvec(link.R, v), la.cross(wi, link.r))


def wrench_to_parent(P: Program, link: DenocLink, n, f):
    """B_{i,p}ᵀ w_i: a wrench (n about C_i, f) in frame i → about C_p, in the parent's frame."""
    return P.vec(la.matvec(link.R, la.add(n, la.cross(link.r, f)))), P.vec(la.matvec(link.R, f))


def project(p, n, f):
    """p_iᵀ w = p_ω·n + p_v·f."""
    return la.dot(p[0], n) + la.dot(p[1], f)


def link_mass_matrix(link: DenocLink):
    """M_i = diag(I_i, m_i 1) as a 6x6 nested list (Eq. 9.2b)."""
    M = [[sp.S.Zero] * 6 for _ in range(6)]
    for r in range(3):
        for c in range(3):
            M[r][c] = link.inertia[r][c]
        M[3 + r][3 + r] = link.mass
    return M


def propagation_matrix(link: DenocLink):
    """B_{i,p} as a 6x6 nested list: [[Rᵀ, O], [−[r_i]× Rᵀ, Rᵀ]] (Eq. 9.4d with the frame change)."""
    Rt = la.transpose(link.R)
    lower = la.matmul([[-x for x in row] for row in la.skew(link.r)], Rt)
    return [Rt[k] + [sp.S.Zero] * 3 for k in range(3)] + [lower[k] + Rt[k] for k in range(3)]


def _matmul6(P: Program, A, B):
    return [[P.let(sum((A[r][k] * B[k][c] for k in range(6) if A[r][k] != 0 and B[k][c] != 0), sp.S.Zero))
             for c in range(6)] for r in range(6)]


def composite_mass_matrices(P: Program, model: RobotModel, L: list[DenocLink]):
    """M̃_i = M_i + Σ_children B_{c,i}ᵀ M̃_c B_{c,i} (Eq. 9.11d), 6x6 about C_i in frame i."""
    n = model.dof
    Mt = [link_mass_matrix(L[i]) for i in range(n)]
    for i in reversed(range(n)):
        par = model.bodies[i].parent
        if par < 0:
            continue
        B = propagation_matrix(L[i])
        Bt = [list(col) for col in zip(*B)]
        moved = _matmul6(P, Bt, _matmul6(P, Mt[i], B))
        Mt[par] = [[P.let(Mt[par][r][c] + moved[r][c]) for c in range(6)] for r in range(6)]
    return Mt


def gim(P: Program, model: RobotModel, kin: Kinematics, L: list[DenocLink] | None = None):
    """The generalized inertia matrix I = N_dᵀ M̃ N_d: i_ij = p_iᵀ M̃_i B_ij p_j (Eq. 9.15b), symmetric."""
    n = model.dof
    L = L or links(P, model, kin)
    Mt = composite_mass_matrices(P, model, L)
    I = [[sp.S.Zero] * n for _ in range(n)]
    for i in range(n):
        p6 = L[i].p[0] + L[i].p[1]
        w6 = [P.let(sum((Mt[i][r][k] * p6[k] for k in range(6) if p6[k] != 0), sp.S.Zero)) for r in range(6)]
        nn, f = w6[:3], w6[3:]
        j = i
        while j >= 0:  # (B_ij^T M~_i p_i)^T p_j = p_i^T M~_i B_ij p_j
            I[i][j] = I[j][i] = P.let(project(L[j].p, nn, f))
            par = model.bodies[j].parent
            if par >= 0:
                nn, f = wrench_to_parent(P, L[j], nn, f)
            j = par
    return I


def inverse_dynamics(P: Program, model: RobotModel, kin: Kinematics, qd, qdd, gravity=True, L=None):
    """τ by Saha's recursive DeNOC inverse dynamics (Section 9.3, Eqs. 9.32a-c, 9.33, 9.35).

    Forward: t_i = B_{i,p} t_p + p_i θ̇_i, ṫ_i = B_{i,p} ṫ_p + Ḃ_{i,p} t_p + p_i θ̈_i + Ω_i p_i θ̇_i with
    Ḃ_{i,p} t_p = (0, ω_p × (ċ_i − ċ_p)) (Eq. 9.16d) and ṫ_0 = ρ = (0, −g) (Eq. 9.35). Backward:
    w_i = M_i ṫ_i + W_i M_i t_i, w̃_i = w_i + Σ B_{c,i}ᵀ w̃_c, τ_i = p_iᵀ w̃_i. Without joint friction and rotor
    inertia (added by the caller like for Newton–Euler).
    """
    n = model.dof
    L = L or links(P, model, kin)
    zero = [sp.S.Zero] * 3
    base_rate = (zero, [-g for g in model.gravity] if gravity else zero)
    t, td, w = [None] * n, [None] * n, [None] * n
    for i, b in enumerate(model.bodies):
        link = L[i]
        tp, tdp = (t[b.parent], td[b.parent]) if b.parent >= 0 else ((zero, zero), base_rate)
        wp_i, v_moved = twist_to_child(link, *tp)  # B t_p
        om = P.vec(la.add(wp_i, la.scale(qd[i], link.p[0])))
        cd = P.vec(la.add(v_moved, la.scale(qd[i], link.p[1])))
        t[i] = (om, cd)
        a_w, a_v = twist_to_child(link, *tdp)  # B t_p-dot
        vp_i = la.matTvec(link.R, tp[1])
        bdot = la.cross(P.vec(wp_i), la.sub(cd, vp_i))  # B-dot t_p, linear part
        omega_p = (la.cross(om, link.p[0]), la.cross(om, link.p[1]))  # Omega_i p_i
        omd = P.vec(la.add(a_w, la.scale(qdd[i], link.p[0]), la.scale(qd[i], omega_p[0])))
        cdd = P.vec(la.add(a_v, bdot, la.scale(qdd[i], link.p[1]), la.scale(qd[i], omega_p[1])))
        td[i] = (omd, cdd)
        P.label("t", i, om + cd), P.label("td", i, omd + cdd)
        Iw = P.vec(la.matvec(link.inertia, om))
        w[i] = (P.vec(la.add(la.matvec(link.inertia, omd), la.cross(om, Iw))), P.vec(la.scale(link.mass, cdd)))
    tau = [None] * n
    for i in reversed(range(n)):
        b = model.bodies[i]
        P.label("wt", i, w[i][0] + w[i][1])
        tau[i] = P.let(project(L[i].p, *w[i]))
        if b.parent >= 0:
            nn, f = wrench_to_parent(P, L[i], *w[i])
            w[b.parent] = (P.vec(la.add(w[b.parent][0], nn)), P.vec(la.add(w[b.parent][1], f)))
    return tau
