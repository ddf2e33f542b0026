"""The inverse-dynamics regressor, the standard parameters and the base parameters (identification issue).

Oracles, all independent of the symbolic regressor:
- the plain-NumPy reference inverse dynamics (recursive Newton–Euler on the numeric model): Y π = τ, and each
  column of Y as the difference τ(π0 + e_k) − τ(π0) of two reference evaluations whose link inertials are set
  from π by a NumPy frame change (``tests/identification_oracle.py``; τ is linear in π, so the difference is exact
  to round-off);
- Pinocchio's ``computeJointTorqueRegressor`` (its parameters are in the same order, about the same frame
  origin, for URDF robots whose link frames are Pinocchio's joint frames) and the rank of its stacked regressor;
- operation counts: ``inverse_dynamics_base`` against the product Y_b β.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from eomgen import derive, load_robot, numpy_module
from eomgen.checks.reference import ReferenceDynamics
from eomgen.quantities import IDENTIFICATION
from eomgen.robot.random_robot import random_dh_data

from conftest import ROOT, require_tool
from identification_oracle import Oracle

ROBOTS = sorted(p.name for p in (ROOT / "robots").iterdir() if p.suffix in (".yaml", ".urdf"))
TOL = 1e-10
NAMES = ["inverse_dynamics_regressor", "standard_parameters", "base_regressor", "base_parameters", "inverse_dynamics_base"]
BASE_ROBOTS = {"khatib_rp.yaml", "khatib_rr.yaml", "kurdila_spherical_rrp.yaml", "saha_planar2r.yaml",
               "symbolic_planar3r.yaml", "saha_stanford.yaml", "ur5.urdf"}
"""Robots whose base functions are also checked here (the 6-DOF others: their regressor; the PUMA's base
functions in the operation-count test; every robot's in `eomgen check`)."""


@functools.lru_cache(maxsize=None)
def _module(path: str, base: bool = True):
    model = load_robot(path)
    return model, numpy_module(model, names=NAMES if base else NAMES[:2])


def _drives(data, rng):
    """Give every joint of a random robot file a rotor, viscous and Coulomb friction (smoothed on one)."""
    for k, link in enumerate(data["links"]):
        link["actuator"] = {"rotor_inertia": float(rng.uniform(1e-5, 1e-4)), "gear_ratio": float(rng.uniform(5, 50))}
        link["friction"] = {"viscous": float(rng.uniform(0, 0.5)), "coulomb": float(rng.uniform(0, 0.3))}
        if k == 1:
            link["friction"]["smoothing"] = 0.05
    return data


@functools.lru_cache(maxsize=None)
def _random_module(seed: int, dof: int, convention: str, tmp: str):
    import yaml

    data = _drives(random_dh_data(seed, dof, convention, prismatic=0.4), np.random.default_rng(seed))
    data["name"] = f"random_{convention}_{seed}"
    path = Path(tmp) / f"{data['name']}.yaml"
    path.write_text(yaml.safe_dump(data))
    return _module(str(path))


def _params(model):
    p = np.array([float(par.default) for par in model.parameters])
    return (p,) if len(p) else ()


def _states(n, k=3, seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, n), rng.normal(size=n), rng.normal(size=n)) for _ in range(k)]


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, float(np.max(np.abs(b)))))


def _check_module(model, mod, base=True):
    p = _params(model)
    ref = ReferenceDynamics(model)
    pi = mod.standard_parameters(*p)
    assert pi.shape == (13 * model.dof,)
    beta = mod.base_parameters(pi, *p) if base else None
    for q, qd, qdd in _states(model.dof):
        tau = ref.rnea(q, qd, qdd)
        Y = mod.inverse_dynamics_regressor(q, qd, qdd, *p)
        assert Y.shape == (model.dof, 13 * model.dof)
        assert _rel(Y @ pi, tau) < TOL
        if base:
            assert beta.shape == (len(mod.BASE_PARAMETERS),)
            assert _rel(mod.base_regressor(q, qd, qdd, *p) @ beta, tau) < TOL
            assert _rel(mod.inverse_dynamics_base(q, qd, qdd, beta, *p), tau) < TOL


@pytest.mark.parametrize("robot", ROBOTS)
def test_regressor_times_parameters_is_reference_torque(robot):
    """Y π = τ on every shipped robot, and Y_b β = τ, inverse_dynamics_base(β) = τ on most (reference RNEA)."""
    base = robot in BASE_ROBOTS
    _check_module(*_module(str(ROOT / "robots" / robot), base), base=base)


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("seed", [3, 7])
def test_random_dh_robots_with_drives(convention, seed, tmp_path_factory):
    """Random DH robots (both conventions, prismatic joints, rotors, viscous/Coulomb/smoothed friction)."""
    model, mod = _random_module(seed, 3, convention, str(tmp_path_factory.mktemp("rand")))
    assert any(b.joint.type == "prismatic" for b in model.bodies)
    _check_module(model, mod)


# ---------------------------------------------------------------------------------- columns, independently
@pytest.mark.parametrize("robot", ["saha_stanford.yaml", "saha_puma.yaml", "kurdila_spherical_rrp.yaml", "ur5.urdf"])
def test_columns_equal_reference_differences(robot):
    """Every column of Y (standard DH frames differ from body frames: the link-frame map is exercised) equals
    τ(π0 + e_k) − τ(π0) from the reference."""
    model, mod = _module(str(ROOT / "robots" / robot), robot in BASE_ROBOTS)
    oracle = Oracle(model)
    for q, qd, qdd in _states(model.dof, 2, seed=5):
        Y = mod.inverse_dynamics_regressor(q, qd, qdd, *_params(model))
        ref = oracle.standard(q, qd, qdd)[0]
        assert np.max(np.abs(Y - ref)) < 1e-9 * max(1.0, np.max(np.abs(ref)))


def test_standard_parameter_names_and_order():
    """Names: per link m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz (link 1 first), then per joint Ia, Fv, Fc;
    π of link 1 of the Stanford arm (standard DH: the file's COM and inertia are in DH frame 1, which is the link
    frame) equals the file's values moved to the frame origin by the parallel-axis theorem, computed here."""
    import yaml

    model, mod = _module(str(ROOT / "robots" / "saha_stanford.yaml"))
    names = mod.STANDARD_PARAMETERS
    assert names[:10] == ("m1", "mcx1", "mcy1", "mcz1", "Ixx1", "Ixy1", "Iyy1", "Ixz1", "Iyz1", "Izz1")
    assert names[60:] == tuple(f"{k}{j}" for j in range(1, 7) for k in ("Ia", "Fv", "Fc"))
    for i, link in enumerate(yaml.safe_load((ROOT / "robots" / "saha_stanford.yaml").read_text())["links"]):
        m, c = float(link["mass"]), np.array(link.get("com", [0, 0, 0]), dtype=float)
        I = {k: float(v) for k, v in link.get("inertia", {}).items()}
        Ic = np.array([[I.get("ixx", 0), I.get("ixy", 0), I.get("ixz", 0)], [I.get("ixy", 0), I.get("iyy", 0), I.get("iyz", 0)],
                       [I.get("ixz", 0), I.get("iyz", 0), I.get("izz", 0)]])
        Io = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))
        want = [m, *(m * c), Io[0, 0], Io[0, 1], Io[1, 1], Io[0, 2], Io[1, 2], Io[2, 2]]
        assert np.allclose(mod.standard_parameters()[10 * i:10 * i + 10], want, rtol=0, atol=1e-13), i


def test_regressor_does_not_depend_on_inertial_values(tmp_path):
    """Two robot files that differ only in masses, COMs and inertias give the same regressor code."""
    import yaml

    from eomgen import generate

    data = yaml.safe_load((ROOT / "robots" / "saha_planar3r.yaml").read_text())
    other = yaml.safe_load((ROOT / "robots" / "saha_planar3r.yaml").read_text())
    for link in other["links"]:
        link["mass"] = 7.5
        link["com"] = [0.01, -0.02, 0.03]
        link["inertia"] = {"ixx": 0.3, "iyy": 0.2, "izz": 0.4}
    texts = []
    for k, d in enumerate((data, other)):
        path = tmp_path / f"r{k}.yaml"
        path.write_text(yaml.safe_dump(d))
        files = generate(load_robot(path), "c", names=["inverse_dynamics_regressor"])
        texts.append(next(t for f, t in files.items() if f.endswith(".c")).split("*/", 1)[1])  # after the preamble
    assert texts[0] == texts[1]


# ---------------------------------------------------------------------------------- base parameters
def test_base_parameters_of_the_planar_2r_are_the_textbook_ones():
    """Planar 2R (standard DH: link frame i at the distal end of link i, a_i from joint i, symbolic lengths a1,
    a2): the inertial base parameters are the classical six (cf. Khalil & Dombre, *Modeling, Identification and
    Control of Robots*, ch. 12, the planar 2R), derived here by hand by moving each link's parameters from its
    tip to its joint (x_joint = x_tip + a_i) and grouping link 2's mass at distance a1 into link 1:
    Izz1 + a1²(m1 + m2) + 2 a1 mcx1 (with the rotor inertia Ia1, which moves exactly like it), mcx1 + a1 m1 +
    a1 m2, mcy1, Izz2 + a2² m2 + 2 a2 mcx2, mcx2 + a2 m2, mcy2; the other drive parameters stay on their own.
    The printed names are parsed back and compared as expressions."""
    import sympy as sp

    model, mod = _module(str(ROOT / "robots" / "saha_planar2r.yaml"))
    s = {name: sp.Symbol(name) for name in mod.STANDARD_PARAMETERS}
    a1, a2 = sp.Symbol("a1"), sp.Symbol("a2")
    got = {sp.expand(sp.sympify(text, locals={**s, "a1": a1, "a2": a2})) for text in mod.BASE_PARAMETERS}
    want = {
        sp.expand(s["Izz1"] + a1 ** 2 * (s["m1"] + s["m2"]) + 2 * a1 * s["mcx1"] + s["Ia1"]),
        sp.expand(s["mcx1"] + a1 * s["m1"] + a1 * s["m2"]),
        s["mcy1"],
        sp.expand(s["Izz2"] + a2 ** 2 * s["m2"] + 2 * a2 * s["mcx2"]),
        sp.expand(s["mcx2"] + a2 * s["m2"]),
        s["mcy2"],
        s["Fv1"], s["Fc1"], s["Ia2"], s["Fv2"], s["Fc2"],
    }
    assert got == want


def test_symbolic_geometry_keeps_combinations_symbolic():
    """With symbolic link lengths (symbolic_planar3r) the combinations are expressions in them, valid at any
    length: β computed by the generated base_parameters at other lengths still gives Y_b β = τ."""
    model, mod = _module(str(ROOT / "robots" / "symbolic_planar3r.yaml"))
    assert any("l2**2*m3" in text for text in mod.BASE_PARAMETERS)
    p = np.array([float(par.default) for par in model.parameters])
    names = [par.name for par in model.parameters]
    p2 = p.copy()
    for k, name in enumerate(names):
        if name in ("l1", "l2", "l3"):
            p2[k] *= 1.7
    ref = ReferenceDynamics(model, p2)
    pi = mod.standard_parameters(p2)
    beta = mod.base_parameters(pi, p2)
    for q, qd, qdd in _states(3):
        assert _rel(mod.base_regressor(q, qd, qdd, p2) @ beta, ref.rnea(q, qd, qdd)) < TOL


def test_inverse_dynamics_base_is_cheaper_than_the_product():
    """inverse_dynamics_base costs fewer operations than Y_b (its own cost) plus the n·b products of Y_b β."""
    model = load_robot(ROOT / "robots" / "saha_puma.yaml")
    d = derive(model)
    base = d.routine("inverse_dynamics_base").op_count()
    yb = d.routine("base_regressor").op_count()
    b = d.equations.base.count
    assert base.mul + base.add < yb.mul + yb.add + 2 * model.dof * b


def test_base_parameters_reject_nothing_and_info_prints_them(capsys):
    """`eomgen info` prints b and every combination."""
    from eomgen.cli import main

    assert main(["info", str(ROOT / "robots" / "saha_planar2r.yaml")]) == 0
    out = capsys.readouterr().out
    model, mod = _module(str(ROOT / "robots" / "saha_planar2r.yaml"))
    assert f"base parameters: {len(mod.BASE_PARAMETERS)}" in out
    for text in mod.BASE_PARAMETERS:
        assert text in out


# ---------------------------------------------------------------------------------- other targets
def test_c_and_octave_and_casadi_regressors_equal_numpy(tmp_path):
    """The same functions from the C (gcc, strict flags), CasADi and Octave targets equal the NumPy module."""
    import casadi  # noqa: F401

    from eomgen import casadi_functions, generate
    from eomgen.targets.c.build import CFunctions, build_shared, write

    path = ROOT / "robots" / "symbolic_planar3r.yaml"
    names = NAMES + ["passivity_regressor", "passivity_base_regressor"]
    model = load_robot(path)
    mod = numpy_module(model, names=names)
    p = _params(model)[0]
    d = derive(model)
    routines = d.routines(names)
    files = generate(model, "c", names=names)
    lib = build_shared(write(files, tmp_path), tmp_path / "libreg.so", tmp_path)
    cfun = CFunctions(lib, model.name, routines)
    fns = casadi_functions(model, names=names)
    pi = mod.standard_parameters(p)
    beta = mod.base_parameters(pi, p)
    q, qd, qdd = _states(3, 1)[0]
    v = qdd[::-1].copy()
    for name, args in [("passivity_regressor", (q, qd, v, qdd)), ("passivity_base_regressor", (q, qd, v, qdd)),("inverse_dynamics_regressor", (q, qd, qdd)), ("standard_parameters", ()),
                       ("base_regressor", (q, qd, qdd)), ("base_parameters", (pi,)),
                       ("inverse_dynamics_base", (q, qd, qdd, beta))]:
        want = getattr(mod, name)(*args, p)
        assert np.max(np.abs(cfun(name, *args, p) - want)) < 1e-12 * max(1, np.abs(want).max()), name
        got = np.array(fns[name](*args, p)).reshape(want.shape) if want.ndim == 1 else np.array(fns[name](*args, p))
        assert np.max(np.abs(got - want)) < 1e-12 * max(1, np.abs(want).max()), name
    octave = require_tool("octave", "apt-get install octave", "run the generated Octave regressor")
    import subprocess

    out = tmp_path / "oct"
    generate(model, "octave", out, names=names)
    fmt = lambda v: "[" + ";".join(repr(float(x)) for x in np.ravel(v)) + "]"  # noqa: E731
    script = (f"p={fmt(p)}; q={fmt(q)}; qd={fmt(qd)}; qdd={fmt(qdd)}; pi={fmt(pi)};"
              f"Y={model.name}_inverse_dynamics_regressor(q,qd,qdd,p); b={model.name}_base_parameters(pi,p);"
              f"t={model.name}_inverse_dynamics_base(q,qd,qdd,b,p); v={fmt(v)};"
              f"P={model.name}_passivity_regressor(q,qd,v,qdd,p); printf('%.17g\\n', [Y(:); b(:); t(:); P(:)]);")
    res = subprocess.run([octave, "--no-gui", "--quiet", "--eval", script], cwd=out, capture_output=True, text=True,
                         timeout=120)
    values = np.array([float(x) for x in res.stdout.split()])
    Y = mod.inverse_dynamics_regressor(q, qd, qdd, p)
    want = np.concatenate([Y.T.ravel(), beta, mod.inverse_dynamics_base(q, qd, qdd, beta, p),
                           mod.passivity_regressor(q, qd, v, qdd, p).T.ravel()])  # Octave: column-major
    assert values.shape == want.shape, res.stderr
    assert np.max(np.abs(values - want)) < 1e-12 * max(1, np.abs(want).max())
    names = [f.name for f in sorted(out.iterdir())]
    assert f"{model.name}_standard_parameter_names.m" in names and f"{model.name}_base_parameter_names.m" in names


def test_casadi_regressor_is_differentiable():
    """CasADi: the Jacobian of Y π with respect to q equals the Jacobian of inverse dynamics (π fixed)."""
    import casadi as ca

    from eomgen import casadi_functions

    model = load_robot(ROOT / "robots" / "khatib_rr.yaml")
    fns = casadi_functions(model, names=["inverse_dynamics_regressor", "inverse_dynamics"], numeric=True)
    _, mod = _module(str(ROOT / "robots" / "khatib_rr.yaml"))
    pi = mod.standard_parameters(*_params(model))
    q, qd, qdd = (ca.SX.sym(x, 2) for x in ("q", "qd", "qdd"))
    J1 = ca.Function("j1", [q, qd, qdd], [ca.jacobian(ca.mtimes(fns["inverse_dynamics_regressor"](q, qd, qdd), pi), q)])
    J2 = ca.Function("j2", [q, qd, qdd], [ca.jacobian(fns["inverse_dynamics"](q, qd, qdd), q)])
    x = _states(2, 1)[0]
    assert np.max(np.abs(np.array(J1(*x)) - np.array(J2(*x)))) < 1e-10


def test_quantity_groups_on_the_command_line(tmp_path):
    """`--quantities identification` emits the five identification functions; the default set has none of them."""
    import ast

    from eomgen.cli import main

    robot = str(ROOT / "robots" / "khatib_rr.yaml")
    assert main(["generate", robot, "--quiet", "--target", "numpy", "--out", str(tmp_path / "a"),
                 "--quantities", "identification"]) == 0
    assert main(["generate", robot, "--quiet", "--target", "numpy", "--out", str(tmp_path / "b")]) == 0
    defs = lambda p: {n.name for n in ast.parse(p.read_text()).body if isinstance(n, ast.FunctionDef)}  # noqa: E731
    assert set(IDENTIFICATION) <= defs(tmp_path / "a" / "khatib_rr.py")
    assert not set(IDENTIFICATION) & defs(tmp_path / "b" / "khatib_rr.py")


# ---------------------------------------------------------------------------------- adaptive control
@pytest.mark.parametrize("robot", ["kurdila_spherical_rrp.yaml", "saha_stanford.yaml", "random"])
def test_passivity_regressors_times_parameters(robot, tmp_path_factory):
    """passivity_regressor π = M a + C v + g (+ drives: Ia a, Fv q̇, Fc sign(q̇)) from the reference (CRBA,
    complex-step Christoffel C, RNEA gravity), and passivity_base_regressor β the same; v = q̇, a = q̈ gives the
    inverse-dynamics regressor."""
    if robot == "random":
        model, _ = _random_module(7, 3, "modified", str(tmp_path_factory.mktemp("rand")))
    else:
        model = load_robot(ROOT / "robots" / robot)
    names = ["passivity_regressor", "passivity_base_regressor", "standard_parameters", "base_parameters",
             "inverse_dynamics_regressor"]
    mod = numpy_module(model, names=names)
    p = _params(model)
    ref = ReferenceDynamics(model)
    pi = mod.standard_parameters(*p)
    beta = mod.base_parameters(pi, *p)
    rng = np.random.default_rng(4)
    for _ in range(3):
        q, qd, v, a = rng.uniform(-np.pi, np.pi, model.dof), *rng.normal(size=(3, model.dof))
        # the reference's M includes the rotor inertias on its diagonal; friction is of the measured q̇
        want = ref.mass_matrix(q) @ a + ref.coriolis_matrix(q, qd) @ v + ref.gravity_torque(q) + ref.friction_torque(qd)
        assert _rel(mod.passivity_regressor(q, qd, v, a, *p) @ pi, want) < TOL
        assert _rel(mod.passivity_base_regressor(q, qd, v, a, *p) @ beta, want) < TOL
        np.testing.assert_allclose(mod.passivity_regressor(q, qd, qd, a, *p), mod.inverse_dynamics_regressor(q, qd, a, *p),
                                   rtol=0, atol=1e-12 * max(1, np.abs(want).max()))
