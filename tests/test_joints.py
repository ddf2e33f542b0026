"""Joint kinds (eomgen.robot.joints): the motion of each kind, its NumPy twin and its subspace.

Each kind's symbolic transform is compared with its NumPy twin and with rotation/translation matrices
written out by hand here; the subspace with the derivative of the motion (d/dq of the transform, in the
body frame); the offset is folded in exactly once (offset o at q = offset 0 at q + o, in the joint and
through whole robots). A helical kind defined only in this file runs through every algorithm, checked
against the explicit Lagrange derivation and the numeric reference: a new kind needs no other code. The
last tests scan eomgen/ so that no module outside the joint module tests the joint type by name.
"""

from __future__ import annotations

import io
import re
import tokenize
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from eomgen.checks.reference import ReferenceDynamics
from eomgen.robot import load_robot
from eomgen.robot.joints import KINDS, JointKind, Prismatic, Revolute, Units, joint_kind, register
from eomgen.robot.model import Body, Inertial, Joint, RobotModel, Transform
from eomgen.robot.random_robot import random_dh_robot
from eomgen import derive
from eomgen.symbolic.kinematics import Kinematics
from eomgen.symbolic.program import Program

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "eomgen"
RNG = np.random.default_rng(20240601)
q = sp.Symbol("q", real=True)


def _axes():
    """Coordinate axes (±), and oblique unit axes."""
    out = [np.eye(3)[k] * s for k in range(3) for s in (1, -1)]
    for _ in range(3):
        a = RNG.normal(size=3)
        out.append(a / np.linalg.norm(a))
    return out


AXES = _axes()


def _num(T: Transform, value):
    R = np.array(T.R.subs(q, value).evalf(30).tolist(), dtype=float)
    p = np.array(T.p.subs(q, value).evalf(30).tolist(), dtype=float).reshape(3)
    return R, p


def _rotation_by_hand(a, t):
    """R = cos t 1 + sin t [a]× + (1 − cos t) a aᵀ (axis-angle, outer-product form)."""
    ax = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.cos(t) * np.eye(3) + np.sin(t) * ax + (1 - np.cos(t)) * np.outer(a, a)


def _elementary(k, t):
    c, s = np.cos(t), np.sin(t)
    return [np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])][k]


# ------------------------------------------------------------------ registry, units
def test_kinds_are_registered_by_name():
    assert joint_kind("revolute") is Revolute and joint_kind("prismatic") is Prismatic
    with pytest.raises(ValueError, match="unknown joint type 'hinge'; expected one of revolute, prismatic"):
        joint_kind("hinge")
    with pytest.raises(ValueError, match="unknown joint type"):
        Joint("j", "hinge", Transform.identity(), sp.ImmutableMatrix([0, 0, 1]))


def test_units():
    assert Revolute.units == Units("rad", "rad/s", "rad/s^2", "N m")
    assert Prismatic.units == Units("m", "m/s", "m/s^2", "N")
    model = load_robot(ROOT / "robots/saha_stanford.yaml")
    assert [b.joint.units.effort for b in model.bodies] == ["N m", "N m", "N", "N m", "N m", "N m"]
    assert [b.joint.type for b in model.bodies] == ["revolute", "revolute", "prismatic", "revolute", "revolute", "revolute"]
    assert model.bodies[2].joint.kind is Prismatic and isinstance(model.bodies[2].joint.motion, Prismatic)


def test_capabilities_are_properties_of_the_motion():
    r, p = Revolute([0, 0, 1]), Prismatic([1, 0, 0])
    assert (r.rotates, r.translates, r.rotation_axis) == (True, False, [0, 0, 1])
    assert (p.rotates, p.translates, p.rotation_axis) == (False, True, None)
    assert r.subspace == ([0, 0, 1], None) and p.subspace == (None, [1, 0, 0])


# ------------------------------------------------------------------ symbolic motion vs NumPy twin vs by hand
@pytest.mark.parametrize("a", AXES, ids=lambda a: np.array2string(a, precision=2))
def test_revolute_motion(a):
    o = float(RNG.uniform(-2, 2))
    sym = Revolute([sp.Float(x, 30) for x in a], sp.Float(o, 30))
    num = Revolute(a, o)
    for t in RNG.uniform(-4, 4, 3):
        R, p = _num(sym.transform(q), t)
        Rn, pn = num.numeric(t)
        by_hand = _rotation_by_hand(a, t + o)
        np.testing.assert_allclose(R, by_hand, atol=1e-14)
        np.testing.assert_allclose(Rn, by_hand, atol=1e-14)
        np.testing.assert_array_equal(p, 0)
        np.testing.assert_array_equal(pn, 0)
        np.testing.assert_allclose(R @ a, a, atol=1e-14)  # the axis is fixed
        k = [j for j in range(3) if abs(a[j]) == 1]
        if k:  # a coordinate axis: the elementary rotation, by the sign of the axis
            np.testing.assert_allclose(R, _elementary(k[0], np.sign(a[k[0]]) * (t + o)), atol=1e-14)


@pytest.mark.parametrize("a", AXES, ids=lambda a: np.array2string(a, precision=2))
def test_prismatic_motion(a):
    o = float(RNG.uniform(-2, 2))
    sym = Prismatic([sp.Float(x, 30) for x in a], sp.Float(o, 30))
    num = Prismatic(a, o)
    for t in RNG.uniform(-4, 4, 3):
        R, p = _num(sym.transform(q), t)
        Rn, pn = num.numeric(t)
        np.testing.assert_array_equal(R, np.eye(3))
        np.testing.assert_array_equal(Rn, np.eye(3))
        np.testing.assert_allclose(p, (t + o) * a, atol=1e-14)
        np.testing.assert_allclose(pn, (t + o) * a, atol=1e-14)


@pytest.mark.parametrize("kind", [Revolute, Prismatic])
def test_placed_numeric_is_origin_then_motion(kind):
    R0 = _rotation_by_hand(AXES[-1], 0.7)
    p0 = RNG.normal(size=3)
    m = kind(AXES[-2], 0.3)
    R, p = m.placed_numeric(R0, p0, 1.1)
    Rm, pm = m.numeric(1.1)
    np.testing.assert_allclose(R, R0 @ Rm, atol=1e-15)
    np.testing.assert_allclose(p, p0 + R0 @ pm, atol=1e-15)
    Rc, pc = m.placed_numeric(R0, p0, 1.1 + 1e-30j)  # complex steps pass through
    assert Rc.dtype == complex and pc.dtype == complex


# ------------------------------------------------------------------ subspace = derivative of the motion
def _vee(W):
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


@pytest.mark.parametrize("kind", [Revolute, Prismatic])
@pytest.mark.parametrize("a", AXES[::2], ids=lambda a: np.array2string(a, precision=2))
def test_subspace_is_the_body_frame_derivative_of_the_motion(kind, a):
    o = float(RNG.uniform(-1, 1))
    sym = kind([sp.Float(x, 30) for x in a], sp.Float(o, 30))
    T = sym.transform(q)
    dR, dp = T.R.diff(q), T.p.diff(q)
    expected = [np.zeros(3) if s is None else np.array(s, dtype=float) for s in kind(a).subspace]
    for t in RNG.uniform(-3, 3, 3):
        R, _ = _num(T, t)
        Rd, pd = _num(Transform(dR, dp), t)
        W = R.T @ Rd  # body-frame angular velocity, as a skew matrix, per unit q̇
        np.testing.assert_allclose(W + W.T, 0, atol=1e-13)
        np.testing.assert_allclose(_vee(W), expected[0], atol=1e-13)
        np.testing.assert_allclose(R.T @ pd, expected[1], atol=1e-13)
        # the NumPy twin by a complex step (exact derivative)
        h = 1e-30
        Rc, pc = kind(a, o).numeric(t + 1j * h)
        np.testing.assert_allclose(_vee(R.T @ (Rc.imag / h)), expected[0], atol=1e-13)
        np.testing.assert_allclose(R.T @ (pc.imag / h), expected[1], atol=1e-13)


# ------------------------------------------------------------------ the offset is folded exactly once
@pytest.mark.parametrize("kind", [Revolute, Prismatic])
def test_offset_folded_once_in_the_joint(kind):
    a = [sp.Rational(2, 3), sp.Rational(-1, 3), sp.Rational(2, 3)]
    o = sp.Rational(3, 7)
    assert kind(a, o).transform(q) == kind(a, 0).transform(q + o)
    num_a = np.array(a, dtype=float)
    for t in (0.0, 0.4, -2.5):
        R1, p1 = kind(num_a, 3 / 7).placed_numeric(np.eye(3), np.ones(3), t)
        R0, p0 = kind(num_a, 0.0).placed_numeric(np.eye(3), np.ones(3), t + 3 / 7)
        np.testing.assert_array_equal(R1, R0)
        np.testing.assert_array_equal(p1, p0)


def _offsets_moved_into_q(model):
    """The model with every joint offset set to 0 (so q must carry it)."""
    return replace(model, bodies=tuple(replace(b, joint=replace(b.joint, offset=sp.S.Zero)) for b in model.bodies))


@pytest.mark.parametrize("seed,convention", [(3, "standard"), (8, "modified")])
def test_offset_folded_once_through_the_robot(seed, convention):
    model = random_dh_robot(seed, 4, convention, prismatic=0.5)
    offsets = np.array([float(b.joint.offset) for b in model.bodies])
    assert np.count_nonzero(offsets) >= 2
    bare = _offsets_moved_into_q(model)
    qv = RNG.uniform(-1, 1, 4)
    ref, ref0 = ReferenceDynamics(model), ReferenceDynamics(bare)
    np.testing.assert_allclose(ref.ee_pose(qv), ref0.ee_pose(qv + offsets), atol=1e-13)
    np.testing.assert_allclose(ref.mass_matrix(qv), ref0.mass_matrix(qv + offsets), atol=1e-12)
    # symbolic kinematics: the same transforms with the offsets in q
    qs = sp.symbols("q1:5", real=True)
    for m, values in ((model, qv), (bare, qv + offsets)):
        P = Program()
        kin = Kinematics(P, m, qs)
        R, p = kin.ee_pose()
        got = _run(P.assignments, [x for row in R for x in row] + list(p), dict(zip(qs, map(sp.Float, values))))
        np.testing.assert_allclose(got, np.concatenate([ref.ee_pose(qv)[:3, :3].ravel(), ref.ee_pose(qv)[:3, 3]]),
                                   atol=1e-12)


def test_offset_is_added_only_in_the_joint_module():
    """No module outside eomgen/robot/joints.py adds a joint offset to anything (``q + joint.offset``)."""
    pattern = re.compile(r"[+-]\s*(?!exc\.)[\w.\[\]]*\boffset\b|(?<!exc\.)\boffset\s*[+-]")  # not an XML error's offset
    hits = [f"{path.relative_to(ROOT)}:{n}: {line.strip()}"
            for path in sorted(PACKAGE.rglob("*.py")) if path.name != "joints.py"
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
            if pattern.search(line.split("#")[0])]
    assert not hits, hits


# ------------------------------------------------------------------ a kind defined here runs everywhere
class Helical(JointKind):
    """Rotation about the axis by θ = q + offset and translation along it by PITCH·θ (a screw)."""

    name = "helical_test"
    units = Units("rad", "rad/s", "rad/s^2", "N m")
    PITCH = sp.Rational(1, 10)

    def angle(self, q):
        return self.variable(q)

    def displacement(self, q):
        return self.PITCH * self.variable(q)

    @property
    def subspace(self):
        return list(self.axis), [self.PITCH * x for x in self.axis]

    def numeric(self, q):
        t = self.variable(q)
        a = np.asarray(self.axis, dtype=float)
        return _rotation_by_hand(a, t), float(self.PITCH) * t * a


@pytest.fixture
def helical():
    register(Helical)
    try:
        yield Helical
    finally:
        del KINDS[Helical.name]


def _screw_robot():
    """Revolute, helical (oblique axis) and prismatic joints, the helical body a tip-like link."""
    def inertial(m, c, d):
        return Inertial(sp.Rational(m), sp.ImmutableMatrix([sp.Rational(x) for x in c]),
                        sp.ImmutableMatrix(sp.diag(*[sp.Rational(x) for x in d])))

    def origin(xyz, rpy=(0, 0, 0)):
        from eomgen.robot.model import rpy as rpy_

        return rpy_([sp.Rational(x) for x in xyz], [sp.Rational(x) for x in rpy])

    j1 = Joint("j1", "revolute", origin(("0", "0", "0.2")), sp.ImmutableMatrix([0, 0, 1]), sp.Rational(1, 5))
    j2 = Joint("j2", Helical.name, origin(("0.3", "0", "0"), ("0.2", "-0.1", "0.4")),
               sp.ImmutableMatrix([sp.Rational(2, 3), sp.Rational(1, 3), sp.Rational(2, 3)]), sp.Rational(-1, 4))
    j3 = Joint("j3", "prismatic", origin(("0", "0.1", "0.25"), ("0.5", "0", "0")), sp.ImmutableMatrix([1, 0, 0]))
    bodies = (
        Body("b1", -1, j1, inertial("2", ("0.1", "0", "0.05"), ("0.02", "0.03", "0.04"))),
        Body("b2", 0, j2, inertial("1.5", ("0.05", "0.02", "0.1"), ("0.01", "0.02", "0.015"))),
        Body("b3", 1, j3, inertial("0.8", ("0", "0.03", "0"), ("0.004", "0.004", "0.002"))),
    )
    tool = Transform(sp.ImmutableMatrix(sp.eye(3)), sp.ImmutableMatrix([sp.Rational(1, 10), 0, 0]))
    return RobotModel("screw", bodies, sp.ImmutableMatrix([0, sp.Rational(-3, 2), sp.Rational(-981, 100)]), tool=tool)


def _run(assignments, outputs, values):
    """Evaluate a straight-line program at numbers (no back-substitution: the closed forms would swell)."""
    env = dict(values)
    for sym, rhs in assignments:
        env[sym] = rhs.xreplace(env).evalf(30)  # exact constants such as cos(1/5) become numbers too
    return np.array([float(sp.sympify(e).xreplace(env).evalf(30)) for e in outputs])


def _by_energy(ref, qv):
    """M(q) = Σ m J_oᵀ J_o + J_ωᵀ (R I_o Rᵀ) J_ω + J_ωᵀ [h]× J_o − J_oᵀ [h]× J_ω (kinetic energy
    ½ m |v_o|² + v_o·(ω × h) + ½ ωᵀ I_o ω about each body origin o, world h = R h_b) and g(q) = ∂V/∂q from the
    reference's forward kinematics only (complex-step derivatives of poses and potential energy): independent
    of every recursion."""
    n, h = len(qv), 1e-30
    poses = ref.body_poses(qv)
    M, g = np.zeros((n, n)), np.zeros(n)
    steps = []
    for k in range(n):
        qc = qv.astype(complex)
        qc[k] += 1j * h
        steps.append(ref.body_poses(qc))
        g[k] = ref.potential_energy(qc).imag / h
    for i, b in enumerate(ref.bodies):
        R, p = poses[i]
        Jo = np.column_stack([(ps.imag / h) for Rs, ps in (st[i] for st in steps)])
        Jw = np.column_stack([np.array([W[2, 1], W[0, 2], W[1, 0]]) for W in
                              ((st[i][0].imag / h) @ R.T for st in steps)])
        hw = R @ b.first_moment
        H = np.array([[0, -hw[2], hw[1]], [hw[2], 0, -hw[0]], [-hw[1], hw[0], 0]])
        M += b.mass * Jo.T @ Jo + Jw.T @ (R @ b.inertia_origin @ R.T) @ Jw + Jw.T @ H @ Jo - Jo.T @ H @ Jw
    return M, g


def test_a_new_kind_is_one_class(helical):
    """Every algorithm (all variants, both Coriolis algorithms, symbolic and numeric parameters) on a robot
    with a helical joint agrees with the numeric reference, whose M and g agree with the energy."""
    from eomgen.symbolic.coriolis import coriolis_matrix

    model = _screw_robot()
    ref = ReferenceDynamics(model)
    qv, qdv, qddv, tauv = RNG.uniform(-1, 1, (4, 3))
    M_energy, g_energy = _by_energy(ref, qv)
    np.testing.assert_allclose(ref.mass_matrix(qv), M_energy, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ref.gravity_torque(qv), g_energy, rtol=1e-12, atol=1e-12)
    C = ref.coriolis_matrix(qv, qdv)  # Christoffel symbols of the (energy-checked) M
    np.testing.assert_allclose(ref.rnea(qv, qdv, qddv), M_energy @ qddv + C @ qdv + g_energy, rtol=1e-10, atol=1e-10)
    expected = {
        "mass_matrix": M_energy,
        "coriolis_matrix": C,
        "gravity": g_energy,
        "inverse_dynamics": M_energy @ qddv + C @ qdv + g_energy,
        "forward_dynamics": np.linalg.solve(M_energy, tauv - C @ qdv - g_energy),
        "ee_pose": ref.ee_pose(qv),
        "ee_jacobian": ref.ee_jacobian(qv),
    }
    for m in (model, model.numeric()):
        d = derive(m)
        values = {s: sp.Float(float(v), 30) for syms, vals in ((d.q, qv), (d.qd, qdv), (d.qdd, qddv), (d.tau, tauv))
                  for s, v in zip(syms, vals)}
        for name, want in expected.items():
            for variant in d.variants(name) or (None,):
                assignments, out = d.program(name, variant)
                got = _run(assignments, list(out), values)
                np.testing.assert_allclose(got, np.ravel(want), rtol=1e-9, atol=1e-9, err_msg=f"{name} {variant}")
        P = Program()
        C_jac = coriolis_matrix(P, m, Kinematics(P, m, d.q), d.qd, algorithm="jacobian")
        got = _run(P.assignments, [x for row in C_jac for x in row], values)
        np.testing.assert_allclose(got, np.ravel(C), rtol=1e-9, atol=1e-9, err_msg="coriolis jacobian")


# ------------------------------------------------------------------ nothing outside the joint module tests the type
KIND_NAMES = {"revolute", "prismatic"}
# Readers and writers map file-format names onto kind names in module-level tables (NAME = {...}); a kind
# name literal is allowed there and nowhere else.
TABLE = re.compile(r"^[A-Z_]+\s*=")


def _violations(path: Path):
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    out = []
    for n, line in enumerate(lines, 1):
        code = line.split("#")[0]
        if re.search(r"\b(PRISMATIC|REVOLUTE|is_prismatic|is_revolute)\b", code):
            out.append((n, line.strip()))
        elif re.search(r"joint\.type\s*(==|!=)|(==|!=)\s*[\w.]*joint\.type\b", code):
            out.append((n, line.strip()))
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.STRING and tok.string.strip("'\"") in KIND_NAMES:
            n = tok.start[0]
            if not TABLE.match(lines[n - 1]) and (n, lines[n - 1].strip()) not in out:
                out.append((n, lines[n - 1].strip()))
    return out


def test_no_module_outside_the_joint_module_branches_on_the_joint_type():
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel == "eomgen/robot/joints.py":
            continue
        hits = _violations(path)
        if hits:
            found[rel] = hits
    assert not found, found


def test_the_scan_finds_type_tests(tmp_path):
    """The scan itself: each form of a type test is caught, a name table is not."""
    bad = tmp_path / "bad.py"
    bad.write_text('a = b.joint.type == "prismatic"\nif kin.is_prismatic(i):\n    pass\nunit = "N" if x else "m"\n'
                   'if j.type != REVOLUTE:\n    pass\nkind = "revolute"\n')
    assert [n for n, _ in _violations(bad)] == [1, 2, 5, 7]
    good = tmp_path / "good.py"
    good.write_text('MOVING = {"revolute": Revolute.name, "continuous": Revolute.name}\nif j.type != "fixed":\n    pass\n')
    assert _violations(good) == []
