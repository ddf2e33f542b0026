"""Oracle tests: eomgen's symbolic output against the closed forms of Saha, "Recursive Robot Dynamics".

Source: S. K. Saha, *Introduction to Robotics*, ch. 9 "Recursive Robot Dynamics".

Saha writes the equations of motion as  I(theta) theta'' + h = tau  (Eq. 9.10a) with h = C theta'' and with
gravity folded into tau; for the planar arms (Exercise 9.11, Eq. 9.42a) as  I theta'' + C theta' = tau^g + tau.
In eomgen's form  M q'' + C q' + g(q) = tau  that means  M = I,  C = C (the book's MCI; for these planar arms
it coincides with the Christoffel-symbol factorization, checked independently), and  g = -tau^g.

Robot files: robots/saha_one_link.yaml (Ex. 9.1), robots/saha_planar2r.yaml (Ex. 9.3),
robots/saha_planar3r.yaml (Table 9.2 / Eq. 9.42). They are symbolic in the link lengths and masses
(YAML ``parameters``), so the book's formulas are built from ``d.params`` and compared exactly.
"""

from __future__ import annotations

import functools
import pathlib

import pytest
import sympy as sp
import yaml

ROBOTS = pathlib.Path(__file__).parents[1] / "robots"
METHODS = ["newton_euler", "lagrange"]
SAHA_FILES = ["saha_one_link", "saha_planar2r", "saha_planar3r", "saha_puma", "saha_stanford", "saha_kuka_kr5"]

R = sp.Rational
sin, cos = sp.sin, sp.cos


# --------------------------------------------------------------------------------------------- helpers
@functools.lru_cache(maxsize=None)
def _derivation(stem: str, method: str):
    # imported here so that a broken/unfinished package fails each test instead of the whole collection
    from eomgen import load_robot
    from eomgen import derive

    return derive(load_robot(ROBOTS / f"{stem}.yaml"), method=method)


@functools.lru_cache(maxsize=None)
def _closed_form(stem: str, method: str, what: str) -> sp.Matrix:
    return sp.Matrix(_derivation(stem, method).closed_form(what))


def _raw(stem: str) -> dict:
    with open(ROBOTS / f"{stem}.yaml") as fh:
        return yaml.safe_load(fh)


def _g(stem: str, axis: int) -> sp.Rational:
    """Magnitude |g| of the file's gravity vector along ``axis``, as an exact rational (9.81 -> 981/100)."""
    return sp.Rational(repr(_raw(stem)["gravity"][axis]))


def assert_same(ours, seed) -> None:
    ours, seed = sp.Matrix(ours), sp.Matrix(seed)
    assert ours.shape == seed.shape, (ours.shape, seed.shape)
    diff = sp.simplify(ours - seed)
    if diff != sp.zeros(*seed.shape):  # second chance for sums of angles sympy does not recombine by itself
        diff = sp.simplify(sp.expand_trig(ours - seed))
    assert diff == sp.zeros(*seed.shape), f"eomgen - book =\n{diff}"


def _syms(stem: str, method: str, names: str):
    d = _derivation(stem, method)
    return d, [d.params[n] for n in names.split()]


# ------------------------------------------------------------------ Example 9.1: one-link arm (Fig. 9.3)
def _one_link(method):
    d, (a, m) = _syms("saha_one_link", method, "a m")
    g = _g("saha_one_link", 0)  # Eq. (9.24d): [f]_1 = [m g, 0, 0]^T -> gravity along +X
    return d, a, m, g


@pytest.mark.parametrize("method", METHODS)
def test_one_link_inertia_eq_9_23f(method):
    """Eq. (9.23f): I = i11 = m a^2 / 3 (thin rod, Eq. 9.23c, mass centre at a/2, Eq. 9.23b).

    The MuPAD printout of Example 9.2 (Fig. 9.4) shows "thdd a^2 m / 2": a typo, its own inputs give m a^2/3.
    """
    d, a, m, g = _one_link(method)
    assert_same(_closed_form("saha_one_link", method, "mass_matrix"), [[m * a**2 / 3]])


@pytest.mark.parametrize("method", METHODS)
def test_one_link_convective_eq_9_24a(method):
    """Eq. (9.24a): C = c11 = 0."""
    _one_link(method)
    assert_same(_closed_form("saha_one_link", method, "coriolis_matrix"), [[0]])


@pytest.mark.parametrize("method", METHODS)
def test_one_link_gravity_eq_9_24c(method):
    """Eq. (9.24c): tau_1 = tau - (1/2) m g a sin(theta)  ->  eomgen gravity term g(q) = +(1/2) m g a sin(q1)."""
    d, a, m, g = _one_link(method)
    (q1,) = d.q
    assert_same(_closed_form("saha_one_link", method, "gravity"), [[m * g * a * sin(q1) / 2]])


@pytest.mark.parametrize("method", METHODS)
def test_one_link_inverse_dynamics_eqs_9_10a_9_23f_9_24c(method):
    """Eq. (9.10a) with (9.23f), (9.24a), (9.24c):  (m a^2/3) theta'' = tau - (1/2) m g a sin(theta)."""
    d, a, m, g = _one_link(method)
    (q1,), (qdd1,) = d.q, d.qdd
    seed = [[m * a**2 / 3 * qdd1 + m * g * a * sin(q1) / 2]]
    assert_same(_closed_form("saha_one_link", method, "inverse_dynamics"), seed)


# ------------------------------------------------------------ Example 9.3: two-link planar arm (Fig. 9.5)
def _planar2r(method):
    d, (a1, a2, m1, m2) = _syms("saha_planar2r", method, "a1 a2 m1 m2")
    return d, a1, a2, m1, m2


def _gim_2r(method):
    d, a1, a2, m1, m2 = _planar2r(method)
    c2 = cos(d.q[1])
    i11 = R(1, 3) * (m1 * a1**2 + m2 * a2**2) + m2 * a1**2 + m2 * a1 * a2 * c2  # Eq. (9.29)
    i21 = R(1, 3) * m2 * a2**2 + R(1, 2) * m2 * a1 * a2 * c2  # Eq. (9.27d)
    i22 = R(1, 3) * m2 * a2**2  # Eq. (9.27a)
    return sp.Matrix([[i11, i21], [i21, i22]])


def _mci_2r(method):
    d, a1, a2, m1, m2 = _planar2r(method)
    t1, t2 = d.qd
    k = R(1, 2) * m2 * a1 * a2 * sin(d.q[1])
    return sp.Matrix(
        [
            [-k * t2, -k * (t1 + t2)],  # Eqs. (9.30d), (9.30c)
            [k * t1, 0],  # Eqs. (9.30b), (9.30a)
        ]
    )


def _tau_g_2r(method):
    """Gravity generalized force tau^g: Eq. (9.42d) of the 3-link arm with link 3 removed (m3 = 0).

    Example 9.3 itself has no gravity; the robot file uses -Y as in Example 9.4.
    """
    d, a1, a2, m1, m2 = _planar2r(method)
    g = _g("saha_planar2r", 1) * -1  # file gravity is [0, -g, 0]
    c1, c12 = cos(d.q[0]), cos(d.q[0] + d.q[1])
    return sp.Matrix(
        [
            [R(1, 2) * g * (-m1 * a1 * c1 - 2 * m2 * (a1 * c1 + R(1, 2) * a2 * c12))],
            [R(1, 2) * g * (-m2 * a2 * c12)],
        ]
    )


@pytest.mark.parametrize("method", METHODS)
def test_planar2r_gim_eqs_9_27a_9_27d_9_29(method):
    """GIM of Example 9.3: i22 (9.27a), i21 = i12 (9.27d), i11 (9.29)."""
    assert_same(_closed_form("saha_planar2r", method, "mass_matrix"), _gim_2r(method))


@pytest.mark.parametrize("method", METHODS)
def test_planar2r_mci_eqs_9_30a_to_9_30d(method):
    """MCI of Example 9.3, Eqs. (9.30a-d).

    The book's DeNOC factorization C coincides with the Christoffel-symbol one for this arm; if eomgen ever
    returns another valid factorization this test (not the h test below) would need relaxing.
    """
    assert_same(_closed_form("saha_planar2r", method, "coriolis_matrix"), _mci_2r(method))


@pytest.mark.parametrize("method", METHODS)
def test_planar2r_vci_eqs_9_31a_9_31b(method):
    """VCI h = C theta' (factorization independent): h1 (9.31b), h2 (9.31a)."""
    d, a1, a2, m1, m2 = _planar2r(method)
    t1, t2 = d.qd
    s2 = sin(d.q[1])
    seed = sp.Matrix(
        [
            [-m2 * a1 * a2 * s2 * (R(1, 2) * t2 + t1) * t2],  # Eq. (9.31b)
            [R(1, 2) * m2 * a1 * a2 * s2 * t1**2],  # Eq. (9.31a)
        ]
    )
    ours = _closed_form("saha_planar2r", method, "coriolis_matrix") * sp.Matrix(d.qd)
    assert_same(ours, seed)


@pytest.mark.parametrize("method", METHODS)
def test_planar2r_gravity_eq_9_42d_two_links(method):
    """g(q) = -tau^g, tau^g from Eq. (9.42d) with m3 = 0 (gravity along -Y)."""
    assert_same(_closed_form("saha_planar2r", method, "gravity"), -_tau_g_2r(method))


@pytest.mark.parametrize("method", METHODS)
def test_planar2r_inverse_dynamics_eq_9_10a(method):
    """Eq. (9.10a) / (9.42a) for two links: tau = I theta'' + h - tau^g, I from (9.27a-9.29), h from (9.31a-b)."""
    d = _planar2r(method)[0]
    qd, qdd = sp.Matrix(d.qd), sp.Matrix(d.qdd)
    seed = _gim_2r(method) * qdd + _mci_2r(method) * qd - _tau_g_2r(method)
    assert_same(_closed_form("saha_planar2r", method, "inverse_dynamics"), seed)


# -------------------------------------------- Example 9.4 / Exercise 9.11: three-link planar arm (Table 9.2)
def _planar3r(method):
    d, p = _syms("saha_planar3r", method, "a1 a2 a3 m1 m2 m3")
    return (d, *p)


def _gim_3r(method):
    """Eq. (9.42b)."""
    d, a1, a2, a3, m1, m2, m3 = _planar3r(method)
    q1, q2, q3 = d.q
    c2, c3, c23 = cos(q2), cos(q3), cos(q2 + q3)
    i11 = (
        R(1, 3) * (m1 * a1**2 + m2 * a2**2 + m3 * a3**2)
        + m2 * a1**2
        + m3 * (a1**2 + a2**2)
        + (m2 + 2 * m3) * a1 * a2 * c2
        + m3 * a3 * (a2 * c3 + a1 * c23)
    )
    i12 = (
        R(1, 3) * (m2 * a2**2 + m3 * a3**2)
        + m3 * a2**2
        + (R(1, 2) * m2 * a2 + m3 * a2) * a1 * c2
        + R(1, 2) * m3 * a3 * (2 * a2 * c3 + a1 * c23)
    )
    i13 = R(1, 3) * m3 * a3**2 + R(1, 2) * m3 * a3 * (a2 * c3 + a1 * c23)
    i22 = R(1, 3) * (m2 * a2**2 + m3 * a3**2) + m3 * (a2**2 + a2 * a3 * c3)
    i23 = R(1, 3) * m3 * a3**2 + R(1, 2) * m3 * a2 * a3 * c3
    i33 = R(1, 3) * m3 * a3**2
    return sp.Matrix([[i11, i12, i13], [i12, i22, i23], [i13, i23, i33]])


def _mci_3r(method):
    """Eq. (9.42c). The book's theta'_{12} / theta'_{123} mean theta'_1 + theta'_2 (+ theta'_3)."""
    d, a1, a2, a3, m1, m2, m3 = _planar3r(method)
    q1, q2, q3 = d.q
    t1, t2, t3 = d.qd
    s2, s3, s23 = sin(q2), sin(q3), sin(q2 + q3)
    A = m2 * a1 * a2 * s2 + m3 * (2 * a1 * a2 * s2 + a1 * a3 * s23)
    B = m3 * (a1 * a3 * s23 + a2 * a3 * s3)
    k3 = m3 * a2 * a3 * s3
    t12, t123 = t1 + t2, t1 + t2 + t3
    return sp.Matrix(
        [
            [-R(1, 2) * (A * t2 + B * t3), -R(1, 2) * (A * t12 + B * t3), -R(1, 2) * B * t123],
            [R(1, 2) * (A * t1 - k3 * t3), -R(1, 2) * k3 * t3, -R(1, 2) * k3 * t123],
            [R(1, 2) * m3 * ((a1 * a3 * s23 + a2 * a3 * s3) * t1 + a2 * a3 * s3 * t2), R(1, 2) * k3 * t12, 0],
        ]
    )


def _tau_g_3r(method):
    """Eq. (9.42d). Typo in the book: the bracket opened after (1/2)g in tau_1^g is never closed."""
    d, a1, a2, a3, m1, m2, m3 = _planar3r(method)
    q1, q2, q3 = d.q
    g = _g("saha_planar3r", 1) * -1  # Example 9.4: gravity along -Y, file gravity [0, -g, 0]
    c1, c12, c123 = cos(q1), cos(q1 + q2), cos(q1 + q2 + q3)
    return sp.Matrix(
        [
            [
                R(1, 2)
                * g
                * (
                    -m1 * a1 * c1
                    - 2 * m2 * (a1 * c1 + R(1, 2) * a2 * c12)
                    - 2 * m3 * (a1 * c1 + a2 * c12 + R(1, 2) * a3 * c123)
                )
            ],
            [R(1, 2) * g * (-m2 * a2 * c12 - 2 * m3 * (a2 * c12 + R(1, 2) * a3 * c123))],
            [R(1, 2) * g * (-m3 * a3 * c123)],
        ]
    )


@pytest.mark.parametrize("method", METHODS)
def test_planar3r_gim_eq_9_42b(method):
    assert_same(_closed_form("saha_planar3r", method, "mass_matrix"), _gim_3r(method))


@pytest.mark.parametrize("method", METHODS)
def test_planar3r_mci_eq_9_42c(method):
    """Eq. (9.42c) as printed equals the Christoffel-symbol factorization (checked independently)."""
    assert_same(_closed_form("saha_planar3r", method, "coriolis_matrix"), _mci_3r(method))


@pytest.mark.parametrize("method", METHODS)
def test_planar3r_vci_eq_9_42c_times_rates(method):
    """h = C theta' with C from Eq. (9.42c) (factorization independent)."""
    d = _planar3r(method)[0]
    qd = sp.Matrix(d.qd)
    assert_same(_closed_form("saha_planar3r", method, "coriolis_matrix") * qd, _mci_3r(method) * qd)


@pytest.mark.parametrize("method", METHODS)
def test_planar3r_gravity_eq_9_42d(method):
    """Eq. (9.42a) puts tau^g on the right-hand side, so eomgen's g(q) = -tau^g."""
    assert_same(_closed_form("saha_planar3r", method, "gravity"), -_tau_g_3r(method))


@pytest.mark.parametrize("method", METHODS)
def test_planar3r_inverse_dynamics_eq_9_42a(method):
    """Eq. (9.42a) solved for the actuator torques: tau = I theta'' + C theta' - tau^g."""
    d = _planar3r(method)[0]
    qd, qdd = sp.Matrix(d.qd), sp.Matrix(d.qdd)
    seed = _gim_3r(method) * qdd + _mci_3r(method) * qd - _tau_g_3r(method)
    assert_same(_closed_form("saha_planar3r", method, "inverse_dynamics"), seed)


def test_planar3r_defaults_reproduce_table_9_2():
    """The file writes Table 9.2(b)'s inertias as m_i a_i^2/12; with the defaults (Table 9.2 a_i, m_i) they
    must round to the printed values 0.00375, 0.00208, 0.00121 and r_i = a_i/2 = 0.15, 0.125, 0.11."""
    p = _raw("saha_planar3r")["parameters"]
    assert (p["a1"], p["a2"], p["a3"], p["m1"], p["m2"], p["m3"]) == (0.3, 0.25, 0.22, 0.5, 0.4, 0.3)
    for i, (izz, r) in enumerate([(0.00375, 0.15), (0.00208, 0.125), (0.00121, 0.11)], start=1):
        assert round(p[f"m{i}"] * p[f"a{i}"] ** 2 / 12, 5) == izz
        assert p[f"a{i}"] / 2 == pytest.approx(r)


# ----------------------------------------------------------------------------------- all Saha robot files
@pytest.mark.parametrize("stem", SAHA_FILES)
def test_saha_robot_file_loads(stem):
    """Tables 9.2-9.5 / Examples 9.1, 9.3 transcriptions parse under the robot-file contract."""
    from eomgen import load_robot

    assert _raw(stem)["name"] == stem
    load_robot(ROBOTS / f"{stem}.yaml")
