"""Oracle tests: textbook closed-form equations of motion versus eomgen's symbolic derivation.

Sources (transcribed into robots/*.yaml, see the comment heading each file):

* Khatib, "Dynamics" (Springer Handbook of Robotics): section 5.3.4 (2-DOF RP) and 5.3.5 (2-DOF RR), mass matrix
  eq. 5.51, Christoffel symbols eq. 5.55, centrifugal/Coriolis split v = C[qd^2] + B[qd qd] eqs. 5.56-5.58,
  gravity eq. 5.63/5.64, equations of motion M qdd + B[qd qd] + C[qd^2] + G = tau.
* Kurdila & Ben-Tzvi, "Dynamics and Control of Robotic Systems": the spherical RRP
  robot of Examples 6.6-6.10 (M and n of Example 6.6, dV/dq and C of Example 6.10, gravity compensation of
  Example 6.8) and the two-link arm of Example 5.15 (Table 5.1, M and n).  Kurdila writes the equations of
  motion as M qdd = tau + n (Example 6.6: tau = M v - n), i.e. n = -(C(q, qd) qd + dV/dq).

The books keep g as a symbol; the robot files use 9.81 m/s^2, so the oracles substitute g = 981/100.

Mapping of Khatib's B/C split to the Christoffel matrix: with b_{i,jk} = 1/2 (m_ijk + m_ikj - m_jki) (eq. 5.55,
symmetric in j, k), Khatib's C (centrifugal, n x n) holds b_{i,jj} and B (Coriolis) holds 2 b_{i,jk} (j < k).
eomgen's coriolis_matrix is C_ij = sum_k b_{i,jk} qd_k, so C(q, qd) qd = C_book [qd^2] + B [qd qd].
"""

from __future__ import annotations

import functools
import pathlib

import pytest
import sympy as sp

from eomgen import load_robot
from eomgen import derive

ROOT = pathlib.Path(__file__).parents[1]
ROBOTS = ROOT / "robots"
METHODS = ("newton_euler", "lagrange")
G = sp.Rational(981, 100)  # the books' symbolic g, as used in the robot files' gravity vectors

sin, cos = sp.sin, sp.cos


@functools.lru_cache(maxsize=None)
def derivation(name: str, method: str):
    return derive(load_robot(ROBOTS / f"{name}.yaml"), method=method)


def _exact(expr):
    """Turn any Floats into Rationals so that 9.81 and 981/100 cancel exactly."""
    return expr.xreplace({f: sp.nsimplify(f, rational=True) for f in expr.atoms(sp.Float)})


def _trig_zero(expr) -> bool:
    """Exact zero test for polynomials in sin/cos of the joint angles: expand the trig functions of sums and
    multiples, write sin(x) = s, cos(x) = c and reduce modulo the Groebner basis {s^2 + c^2 - 1}."""
    e = sp.expand(sp.expand_trig(expr))
    if e == 0:
        return True
    args = {f.args[0] for f in e.atoms(sp.sin, sp.cos)}
    if not args or not all(a.is_Symbol for a in args):
        return False
    s = {a: sp.Dummy(f"s_{a}") for a in args}
    c = {a: sp.Dummy(f"c_{a}") for a in args}
    e = e.xreplace({**{sp.sin(a): s[a] for a in args}, **{sp.cos(a): c[a] for a in args}})
    others = sorted(e.free_symbols - set(s.values()) - set(c.values()), key=str)
    gens = [s[a] for a in args] + [c[a] for a in args] + others
    try:
        _, r = sp.reduced(e, [s[a] ** 2 + c[a] ** 2 - 1 for a in args], *gens, order="lex")
    except sp.PolynomialError:
        return False
    return r == 0


def assert_same(ours, seed):
    """ours == seed exactly: entry-wise algebraic zero test, falling back to sympy.simplify(ours - seed) == 0."""
    ours, seed = sp.Matrix(ours), sp.Matrix(seed)
    assert ours.shape == seed.shape, (ours.shape, seed.shape)
    diff = _exact(ours - seed)
    bad = [(i, j) for i in range(diff.rows) for j in range(diff.cols) if not _trig_zero(diff[i, j])]
    for i, j in bad:
        left = sp.simplify(diff[i, j])
        assert left == 0, f"entry [{i}, {j}]: eomgen - book = {left}"


def christoffel_from_khatib(B, C, qd):
    """2-DOF: the Christoffel matrix C_ij = sum_k b_{i,jk} qd_k from Khatib's B = [2 b_{i,12}], C = [b_{i,jj}]."""
    b = {}
    for i in range(2):
        b[i, 0, 0] = C[i, 0]
        b[i, 1, 1] = C[i, 1]
        b[i, 0, 1] = b[i, 1, 0] = B[i, 0] / 2
    return sp.Matrix(2, 2, lambda i, j: sum(b[i, j, k] * qd[k] for k in range(2)))


def khatib_eom(M, B, C, Gv, d):
    """Khatib's equations of motion: tau = M qdd + B [qd1 qd2] + C [qd1^2, qd2^2] + G."""
    qd, qdd = d.qd, d.qdd
    return M * sp.Matrix(qdd) + B * (qd[0] * qd[1]) + C * sp.Matrix([qd[0] ** 2, qd[1] ** 2]) + Gv


# ---------------------------------------------------------------------------------------------------------------
# Khatib 5.3.4: 2-DOF RP manipulator (q1 = theta1, q2 = d2)
# ---------------------------------------------------------------------------------------------------------------


def khatib_rp(d):
    p = d.params
    m1, m2, l1, Izz1, Izz2 = (p[k] for k in ("m1", "m2", "l1", "Izz1", "Izz2"))
    th1, d2 = d.q
    M = sp.Matrix([[m1 * l1**2 + Izz1 + m2 * d2**2 + Izz2, 0], [0, m2]])  # "Finally, the matrix M is"
    B = sp.Matrix([2 * m2 * d2, 0])  # "Matrix B": 2 b_112 with m_112 = 2 m2 d2
    C = sp.Matrix([[0, 0], [-m2 * d2, 0]])  # "Matrix C": b_211 = -m2 d2
    Gv = sp.Matrix([(m1 * l1 + m2 * d2) * G * cos(th1), m2 * G * sin(th1)])  # "0G ="
    return M, B, C, Gv


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rp_mass_matrix(method):
    d = derivation("khatib_rp", method)
    assert_same(d.closed_form("mass_matrix"), khatib_rp(d)[0])


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rp_coriolis_matrix(method):
    d = derivation("khatib_rp", method)
    _, B, C, _ = khatib_rp(d)
    ours = d.closed_form("coriolis_matrix")
    # Christoffel matrix [[m2 d2 d2dot, m2 d2 th1dot], [-m2 d2 th1dot, 0]] built from the book's b_{i,jk}
    assert_same(ours, christoffel_from_khatib(B, C, d.qd))
    # and the book's vector v = B [th1dot d2dot] + C [th1dot^2, d2dot^2] ("Vector V")
    assert_same(ours * sp.Matrix(d.qd), B * (d.qd[0] * d.qd[1]) + C * sp.Matrix([d.qd[0] ** 2, d.qd[1] ** 2]))


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rp_gravity(method):
    d = derivation("khatib_rp", method)
    assert_same(d.closed_form("gravity"), khatib_rp(d)[3])


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rp_equations_of_motion(method):
    # Book typo: the acceleration vector is printed [th1ddot, d2dot]^T; it must be [th1ddot, d2ddot]^T.
    d = derivation("khatib_rp", method)
    assert_same(d.closed_form("inverse_dynamics"), khatib_eom(*khatib_rp(d), d))


# ---------------------------------------------------------------------------------------------------------------
# Khatib 5.3.5: 2-DOF RR manipulator (q1 = theta1, q2 = theta2 relative)
# ---------------------------------------------------------------------------------------------------------------


def khatib_rr(d):
    p = d.params
    m1, m2, l1, l2, Izz1, Izz2 = (p[k] for k in ("m1", "m2", "l1", "l2", "Izz1", "Izz2"))
    th1, th2 = d.q
    C2, S2, C1, C12 = cos(th2), sin(th2), cos(th1), cos(th1 + th2)
    m12 = m2 * (l2**2 + l1 * l2 * C2) + Izz2
    M = sp.Matrix(
        [[m1 * l1**2 + Izz1 + m2 * (l1**2 + l2**2 + 2 * l1 * l2 * C2) + Izz2, m12], [m12, l2**2 * m2 + Izz2]]
    )
    B = sp.Matrix([-2 * l1 * l2 * m2 * S2, 0])  # "Matrix B": 2 b_112 = m_112
    C = sp.Matrix([[0, -l1 * l2 * m2 * S2], [l1 * l2 * m2 * S2, 0]])  # "Matrix C": b_122 = m_122, b_211 = -m_112/2
    Gv = sp.Matrix([((m1 + m2) * l1 * C1 + m2 * l2 * C12) * G, m2 * l2 * C12 * G])  # "0G ="
    return M, B, C, Gv


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rr_mass_matrix(method):
    d = derivation("khatib_rr", method)
    assert_same(d.closed_form("mass_matrix"), khatib_rr(d)[0])


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rr_coriolis_matrix(method):
    d = derivation("khatib_rr", method)
    _, B, C, _ = khatib_rr(d)
    ours = d.closed_form("coriolis_matrix")
    # Christoffel matrix -l1 l2 m2 S2 [[th2dot, th1dot + th2dot], [-th1dot, 0]]
    assert_same(ours, christoffel_from_khatib(B, C, d.qd))
    assert_same(ours * sp.Matrix(d.qd), B * (d.qd[0] * d.qd[1]) + C * sp.Matrix([d.qd[0] ** 2, d.qd[1] ** 2]))


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rr_gravity(method):
    d = derivation("khatib_rr", method)
    assert_same(d.closed_form("gravity"), khatib_rr(d)[3])


@pytest.mark.parametrize("method", METHODS)
def test_khatib_rr_equations_of_motion(method):
    d = derivation("khatib_rr", method)
    assert_same(d.closed_form("inverse_dynamics"), khatib_eom(*khatib_rr(d), d))


# ---------------------------------------------------------------------------------------------------------------
# Kurdila & Ben-Tzvi, Examples 6.6-6.10: spherical RRP robot (q1 = theta1, q2 = theta2, q3 = d_qr)
# ---------------------------------------------------------------------------------------------------------------


def kurdila_spherical(d):
    p = d.params
    m2, m3, dpq, yqc2 = (p[k] for k in ("m2", "m3", "d_pq", "y_qc2"))
    th1, th2, dqr = d.q
    th1d, th2d, dqrd = d.qd
    s2, c2 = sin(th2), cos(th2)
    # Example 6.6 (= Example 6.10)
    M = sp.Matrix(
        [
            [m3 * (dpq**2 + s2**2 * dqr**2) + m2 * (dpq - yqc2) ** 2, m3 * c2 * dpq * dqr, m3 * s2 * dpq],
            [m3 * c2 * dpq * dqr, m3 * dqr**2, 0],
            [m3 * s2 * dpq, 0, m3],
        ]
    )
    # Example 6.6, tau = M v - n
    n = sp.Matrix(
        [
            -m3 * (dqr * (2 * s2 * th1d * dqrd - dpq * th2d**2) * s2 + 2 * dpq * th2d * dqrd * c2
                   + th1d * th2d * dqr**2 * sin(2 * th2)),
            sp.Rational(1, 2) * m3 * dqr * (-4 * th2d * dqrd + th1d**2 * dqr * sin(2 * th2) - 2 * G * s2),
            m3 * (dqr * (th2d**2 + th1d**2 * s2**2) + G * c2),
        ]
    )
    # Example 6.10 dV/dq (= the gravity compensation term of Example 6.8)
    dV = sp.Matrix([0, m3 * G * dqr * s2, -m3 * G * c2])
    # Example 6.10, matrix C.  Book typo: the last term of C_13 is printed cos(theta2) d_pq "d_2 dot"; it must be
    # cos(theta2) d_pq theta2_dot (the Christoffel matrix, and C qd = -n - dV/dq, require it).
    C = sp.Matrix(
        [
            [
                s2 * m3 * dqr * (c2 * dqr * th2d + s2 * dqrd),
                m3 * (s2 * dqr * (c2 * dqr * th1d - dpq * th2d) + c2 * dpq * dqrd),
                m3 * (dqr * th1d * s2**2 + c2 * dpq * th2d),
            ],
            [-sp.Rational(1, 2) * sin(2 * th2) * m3 * dqr**2 * th1d, m3 * dqr * dqrd, m3 * dqr * th2d],
            [-(s2**2) * m3 * dqr * th1d, -m3 * dqr * th2d, 0],
        ]
    )
    return M, n, dV, C


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_spherical_mass_matrix(method):
    d = derivation("kurdila_spherical_rrp", method)
    assert_same(d.closed_form("mass_matrix"), kurdila_spherical(d)[0])


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_spherical_gravity(method):
    d = derivation("kurdila_spherical_rrp", method)
    assert_same(d.closed_form("gravity"), kurdila_spherical(d)[2])


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_spherical_coriolis_matrix(method):
    d = derivation("kurdila_spherical_rrp", method)
    assert_same(d.closed_form("coriolis_matrix"), kurdila_spherical(d)[3])


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_spherical_equations_of_motion(method):
    d = derivation("kurdila_spherical_rrp", method)
    M, n, _, _ = kurdila_spherical(d)
    assert_same(d.closed_form("inverse_dynamics"), M * sp.Matrix(d.qdd) - n)  # Example 6.6: tau = M qdd - n


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_spherical_passivity_torque(method):
    """Example 6.10 / eq. 6.39: the passivity controller's model term M a + C v + dV/dq with the book's M, C, dV/dq."""
    d = derivation("kurdila_spherical_rrp", method)
    M, _, dV, C = kurdila_spherical(d)
    assert_same(d.closed_form("passivity_torque", simplify=False), M * sp.Matrix(d.a) + C * sp.Matrix(d.v) + dV)


# ---------------------------------------------------------------------------------------------------------------
# Kurdila & Ben-Tzvi, Example 5.15: two-link arm, DH Table 5.1 (q1 = Theta1, q2 = Theta2 relative)
# ---------------------------------------------------------------------------------------------------------------


def kurdila_two_link(d):
    p = d.params
    m1, m2, L1, L2 = (p[k] for k in ("m1", "m2", "L1", "L2"))
    T1, T2 = d.q
    T1d, T2d = d.qd
    M = sp.Matrix(
        [
            [(m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * cos(T2), m2 * L2 * (L2 + L1 * cos(T2))],
            [m2 * L2 * (L2 + L1 * cos(T2)), m2 * L2**2],
        ]
    )
    # The book prints n over three lines; its first entry is wrapped: n is 2 x 1 (M qdd = n, no actuation).
    n = sp.Matrix(
        [
            m2 * L1 * L2 * T2d**2 * sin(T2) + 2 * m2 * L1 * L2 * T1d * T2d * sin(T2)
            - m2 * G * L2 * cos(T1 + T2) - (m1 + m2) * G * L1 * cos(T1),
            -m2 * L2 * (L1 * T1d**2 * sin(T2) + G * cos(T1 + T2)),
        ]
    )
    return M, n


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_two_link_mass_matrix(method):
    d = derivation("kurdila_two_link", method)
    assert_same(d.closed_form("mass_matrix"), kurdila_two_link(d)[0])


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_two_link_gravity_and_velocity_terms(method):
    d = derivation("kurdila_two_link", method)
    _, n = kurdila_two_link(d)
    at_rest = {v: 0 for v in d.qd}
    # gravity = dV/dq with V = m1 g L1 sin(T1) + m2 g (L1 sin(T1) + L2 sin(T1 + T2)) = -n(q, 0)
    assert_same(d.closed_form("gravity"), -n.xreplace(at_rest))
    # C(q, qd) qd = -(n - n(q, 0))
    assert_same(d.closed_form("coriolis_matrix") * sp.Matrix(d.qd), -(n - n.xreplace(at_rest)))


@pytest.mark.parametrize("method", METHODS)
def test_kurdila_two_link_equations_of_motion(method):
    d = derivation("kurdila_two_link", method)
    M, n = kurdila_two_link(d)
    assert_same(d.closed_form("inverse_dynamics"), M * sp.Matrix(d.qdd) - n)


def test_kurdila_two_link_ee_pose():
    # Table 5.1: frame 2 sits at mass m2, position L1 (C1, S1) + L2 (C12, S12), rotated by Theta1 + Theta2 about z0.
    d = derivation("kurdila_two_link", "newton_euler")
    p = d.params
    T1, T2 = d.q
    c, s = cos(T1 + T2), sin(T1 + T2)
    pose = sp.Matrix(
        [
            [c, -s, 0, p["L1"] * cos(T1) + p["L2"] * c],
            [s, c, 0, p["L1"] * sin(T1) + p["L2"] * s],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
        ]
    )
    assert_same(d.closed_form("ee_pose"), pose)


# ---------------------------------------------------------------------------------------------------------------
# symbolic_planar3r (no book): independent M = sum m Jv^T Jv + Jw^T R I R^T Jw and g = dV/dq
# ---------------------------------------------------------------------------------------------------------------


def planar3r_reference(d):
    p = d.params
    q = d.q
    M = sp.zeros(3)
    V = 0
    origin = sp.zeros(3, 1)
    angle = 0
    for i in range(3):
        k = i + 1
        angle = angle + q[i]
        R = sp.Matrix([[cos(angle), -sin(angle), 0], [sin(angle), cos(angle), 0], [0, 0, 1]])
        origin = origin + R * sp.Matrix([p[f"l{k}"], 0, 0])  # standard DH: frame i at the distal end of link i
        com = origin + R * sp.Matrix([p[f"cx{k}"], p[f"cy{k}"], p[f"cz{k}"]])
        I = sp.Matrix(
            [
                [p[f"Ixx{k}"], p[f"Ixy{k}"], p[f"Ixz{k}"]],
                [p[f"Ixy{k}"], p[f"Iyy{k}"], p[f"Iyz{k}"]],
                [p[f"Ixz{k}"], p[f"Iyz{k}"], p[f"Izz{k}"]],
            ]
        )
        Jv = com.jacobian(q)
        Jw = sp.Matrix(3, 3, lambda r, j: 1 if (r == 2 and j <= i) else 0)
        M += p[f"m{k}"] * Jv.T * Jv + Jw.T * R * I * R.T * Jw
        V += p[f"m{k}"] * G * com[1]  # gravity (0, -g, 0)
    return M, sp.Matrix([sp.diff(V, qi) for qi in q])


@pytest.mark.parametrize("method", METHODS)
def test_symbolic_planar3r_against_jacobian_formula(method):
    d = derivation("symbolic_planar3r", method)
    M_ref, g_ref = planar3r_reference(d)
    M = d.closed_form("mass_matrix")
    assert_same(M, M_ref)
    assert_same(d.closed_form("gravity"), g_ref)
    # planar motion: only Izz_i of the six inertia entries reaches the joint space
    for k in (1, 2, 3):
        for name in ("Ixx", "Iyy", "Ixy", "Ixz", "Iyz"):
            assert d.params[f"{name}{k}"] not in M.free_symbols
        assert d.params[f"Izz{k}"] in M.free_symbols
