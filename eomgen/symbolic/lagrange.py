"""Explicit Lagrange formulation: the independent symbolic cross-check of the Newton–Euler path.

M = Σ m_i J_viᵀ J_vi + J_ωiᵀ R_i I_i R_iᵀ J_ωi with J_vi obtained by differentiating the COM position,
g = ∂V/∂q (= −Σ J_viᵀ m_i g), and C from the Christoffel symbols of M. Full expressions, no temporaries:
slow beyond about 4 DOF, which is fine for a cross-check.
"""

from __future__ import annotations

import sympy as sp

from ..robot.model import PRISMATIC, RobotModel


def _motion(joint, qi):
    a = sp.Matrix(joint.axis)
    T = sp.eye(4)
    if joint.type == PRISMATIC:
        T[:3, 3] = a * qi
    else:
        K = sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        T[:3, :3] = sp.eye(3) + sp.sin(qi) * K + (1 - sp.cos(qi)) * K * K
    return T


def world_transforms(model: RobotModel, q):
    out = []
    for i, b in enumerate(model.bodies):
        T = b.joint.origin.matrix() * _motion(b.joint, q[i] + b.joint.offset)
        if b.parent >= 0:
            T = out[b.parent] * T
        out.append(T)
    return out


def lagrange_terms(model: RobotModel, q, qd):
    """(M, C, g) as sympy matrices of full expressions."""
    n = model.dof
    qv = sp.Matrix(q)
    Ts = world_transforms(model, q)
    M = sp.zeros(n, n)
    V = sp.S.Zero
    g_vec = sp.Matrix(model.gravity)
    for i, b in enumerate(model.bodies):
        T = Ts[i]
        R = T[:3, :3]
        pc = T[:3, :3] * sp.Matrix(b.inertial.com) + T[:3, 3]
        Jv = pc.jacobian(qv)
        Jw = sp.zeros(3, n)
        for j in model.chain(i):
            if model.bodies[j].joint.type != PRISMATIC:
                Jw[:, j] = Ts[j][:3, :3] * sp.Matrix(model.bodies[j].joint.axis)
        m = b.inertial.mass
        M += m * Jv.T * Jv + Jw.T * (R * sp.Matrix(b.inertial.inertia) * R.T) * Jw
        V += -m * (g_vec.T * pc)[0]
    g = sp.Matrix([sp.diff(V, qi) for qi in q])
    dM = [M.diff(qk) for qk in q]
    C = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            C[i, j] = sum(
                sp.Rational(1, 2) * (dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * qd[k] for k in range(n)
            )
    return M, C, g


def lagrange_kinematics(model: RobotModel, q):
    """(T_ee 4x4, J 6xn) from plain 4x4 products and differentiation of the end-effector position."""
    n = model.dof
    Ts = world_transforms(model, q)
    T = Ts[-1] * model.tool.matrix()
    J = sp.zeros(6, n)
    J[:3, :] = T[:3, 3].jacobian(sp.Matrix(q))
    for j in model.chain(n - 1):
        if model.bodies[j].joint.type != PRISMATIC:
            J[3:, j] = Ts[j][:3, :3] * sp.Matrix(model.bodies[j].joint.axis)
    return T, J
