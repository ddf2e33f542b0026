"""Actuators and friction: reflected rotor inertia G² J_m and τ_f = F_v q̇ + F_c sign(q̇) (or tanh(q̇/ε)).

Oracles: Kurdila & Ben-Tzvi, *Dynamics and Control of Robotic Systems*, §6.9 — Example 6.11 (DC motor on joint 1 of the spherical RRP arm: M + diag(J1, 0, 0); with
negligible inductance the back EMF adds the damping k_t k_b / R θ̇1), Example 6.13 (lead-screw linear motor:
(m_T + J/c²) ẍ = f); a damped pendulum's analytic decay and period; and the independent numeric reference.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp
import yaml

from conftest import ROOT, shipped_model

PI = np.pi


def _write(tmp_path, data, name="robot.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _raw(stem):
    return yaml.safe_load((ROOT / "robots" / f"{stem}.yaml").read_text())


@functools.lru_cache(maxsize=None)
def _actuated_rrp(tmp_dir: str):
    """Kurdila's spherical RRP arm with a motor on every joint and mixed friction (symbolic J1 on joint 1)."""
    from pathlib import Path

    from eomgen import load_robot

    d = _raw("kurdila_spherical_rrp")
    d["name"] = "rrp_actuated"
    d["parameters"].update({"J1": 0.3, "kt": 0.05, "kb": 0.05, "R": 2.0})
    d["links"][0]["actuator"] = {"rotor_inertia": "J1"}  # direct drive, G = 1 (Example 6.11)
    d["links"][0]["friction"] = {"viscous": "kt*kb/R"}  # back EMF with negligible inductance (Example 6.11, 2.)
    d["links"][1]["actuator"] = {"rotor_inertia": 2e-4, "gear_ratio": 50}
    d["links"][1]["friction"] = {"viscous": 0.1, "coulomb": 0.4, "smoothing": 0.05}
    d["links"][2]["actuator"] = {"rotor_inertia": 1e-5, "gear_ratio": "2*pi/0.005"}  # lead screw, 5 mm per turn
    d["links"][2]["friction"] = {"viscous": 2.0, "coulomb": 1.0}
    return load_robot(_write(Path(tmp_dir), d))


@pytest.fixture(scope="module")
def rrp(tmp_path_factory):
    return _actuated_rrp(str(tmp_path_factory.mktemp("rrp")))


def test_example_6_11_motor_inertia_adds_to_m11_only(rrp):
    """Ex. 6.11: (M(q) + diag(J1, 0, 0)) q̈ = n + τ; the other joints' motors add G² J_m to their own entry."""
    from eomgen import derive

    plain = derive(shipped_model("kurdila_spherical_rrp")).closed_form("mass_matrix")
    d = derive(rrp)
    J1 = d.params["J1"]
    expected = plain + sp.diag(J1, sp.Float(2e-4) * 50**2, sp.Float(1e-5) * (2 * sp.pi / sp.Float(0.005)) ** 2)
    diff = sp.simplify(d.closed_form("mass_matrix") - expected)
    assert all(abs(float(e)) < 1e-12 for e in diff.evalf())


def test_example_6_11_back_emf_is_viscous_damping(rrp):
    """Ex. 6.11 case 2: τ1 gains J1 θ̈1 + (k_t k_b / R) θ̇1 over the bare arm; joints 2, 3 their own terms."""
    from eomgen import derive

    plain = derive(shipped_model("kurdila_spherical_rrp"))
    d = derive(rrp)
    p = d.params
    (qd1, qd2, qd3), (qdd1, qdd2, qdd3) = d.qd, d.qdd
    bare = plain.closed_form("inverse_dynamics", simplify=False).xreplace(dict(zip(plain.qd + plain.qdd, d.qd + d.qdd)))
    got = d.closed_form("inverse_dynamics", simplify=False) - bare
    armature3 = sp.Float(1e-5) * (2 * sp.pi / sp.Float(0.005)) ** 2
    expected = [
        p["J1"] * qdd1 + p["kt"] * p["kb"] / p["R"] * qd1,
        sp.Float(0.5) * qdd2 + sp.Float(0.1) * qd2 + sp.Float(0.4) * sp.tanh(qd2 / sp.Float(0.05)),
        armature3 * qdd3 + 2 * qd3 + sp.sign(qd3),
    ]
    for g, e in zip(got, expected):
        residual = sp.expand(g - e).xreplace({s: v for s, v in zip(d.params.values(), [1.3, 0.7, 1.1, 0.3, 0.2, 0.3, 0.05, 0.05, 2.0])})
        assert abs(float(residual.evalf(subs={qd1: 0.3, qd2: -0.2, qd3: 0.1, qdd1: 1.0, qdd2: 2.0, qdd3: -1.0}))) < 1e-9


def test_example_6_13_lead_screw_reflected_inertia(tmp_path):
    """Ex. 6.13: a stage of mass m_T on a lead screw of pitch c (m/rad), rotor J: (m_T + J/c²) ẍ = f."""
    from eomgen import load_robot
    from eomgen import derive

    data = {
        "name": "linear_motor",
        "gravity": [0, 0, 0],
        "parameters": {"m_T": 2.0, "J": 1e-4, "c": 0.001},
        "links": [{"joint": "prismatic", "mass": "m_T", "actuator": {"rotor_inertia": "J", "gear_ratio": "1/c"}}],
    }
    d = derive(load_robot(_write(tmp_path, data)))
    m_T, J, c = (d.params[k] for k in ("m_T", "J", "c"))
    for method in ("newton_euler", "lagrange", "denoc"):
        d = derive(d.model, method)
        assert sp.simplify(d.closed_form("inverse_dynamics")[0] - (m_T + J / c**2) * d.qdd[0]) == 0
        assert sp.simplify(d.closed_form("forward_dynamics")[0] - d.tau[0] / (m_T + J / c**2)) == 0


def _numpy(model, variant=None):
    from eomgen import derive
    from eomgen.ir.module import module_of
    from eomgen.targets import target
    from eomgen.targets.base import load_module

    d = derive(model)
    routines = [d.routine(r.name, variant) if variant and r.name == "forward_dynamics" else r for r in d.routines()]
    (text,) = target("numpy").files(module_of(model, routines)).values()
    return load_module(text, f"{model.name}_{variant}")


@pytest.mark.parametrize("variant", ["ldlt", "aba"])
def test_generated_code_matches_reference_with_drives(rrp, variant):
    """Every quantity of the generated NumPy code vs the reference (which adds armature and friction itself)."""
    from eomgen.checks.suite import call, random_states, reference_values
    from eomgen.checks.reference import ReferenceDynamics
    from eomgen.quantities import DEFAULT_QUANTITIES as QUANTITIES

    mod = _numpy(rrp, variant)
    ref = ReferenceDynamics(rrp)
    p = np.array([float(par.default) for par in rrp.parameters])
    q, qd, qdd, tau = random_states(3, 4, seed=3)
    for s in range(4):
        want = reference_values(ref, q[s], qd[s], qdd[s], tau[s])
        for name in QUANTITIES:
            got = call(mod, name, q[s], qd[s], qdd[s], tau[s], p)
            assert np.max(np.abs(got - want[name])) / max(1.0, np.max(np.abs(want[name]))) < 1e-9, (name, s)


def test_friction_sign_and_smooth_option(rrp):
    """τ(q, q̇, 0) − τ(q, 0, 0) − (C q̇) is the friction: F_v q̇ + F_c sign(q̇), tanh(q̇/ε) on joint 2, and
    sign(0) = 0 (no friction at rest)."""
    mod = _numpy(rrp)
    p = np.array([float(par.default) for par in rrp.parameters])
    q = np.array([0.3, -0.7, 0.4])
    for qd in (np.array([0.2, -0.01, 0.05]), np.array([-0.4, 0.3, -0.02])):
        z = np.zeros(3)
        tf = mod.inverse_dynamics(q, qd, z, p) - mod.inverse_dynamics(q, z, z, p) - mod.coriolis_matrix(q, qd, p) @ qd
        Fv1 = 0.05 * 0.05 / 2.0
        expected = [Fv1 * qd[0], 0.1 * qd[1] + 0.4 * np.tanh(qd[1] / 0.05), 2.0 * qd[2] + 1.0 * np.sign(qd[2])]
        np.testing.assert_allclose(tf, expected, atol=1e-12)
    z = np.zeros(3)
    np.testing.assert_allclose(mod.inverse_dynamics(q, z, z, p), mod.gravity(q, p), atol=1e-12)


def test_ir_uses_only_sign_and_tanh_for_friction(rrp):
    """Printers must handle exactly these functions: sin, cos (kinematics), sign, tanh (friction)."""
    from eomgen import derive

    found = set()
    for r in derive(rrp).routines():
        for e in [rhs for _, rhs in r.assignments] + [x for o in r.outputs for x in o.exprs]:
            found |= {type(f).__name__ for f in sp.sympify(e).atoms(sp.Function)}
    assert found == {"sin", "cos", "sign", "tanh"}


def test_damped_pendulum_with_rotor_decay_and_period(tmp_path):
    """Rod pendulum (Ex. 9.1 link) + geared rotor + viscous friction, small amplitude: θ̈ + 2ζω θ̇ + ω² θ = 0
    with I = m a²/3 + G² J_m, ω² = (m g a/2)/I, 2ζω = F_v / I. Checks amplitude decay exp(−F_v t/2I) and the
    damped period 2π/√(ω² − (F_v/2I)²), i.e. armature, friction and the integrator together."""
    from eomgen import load_robot
    from eomgen.simulate import simulate

    d = _raw("saha_one_link")
    d["name"] = "damped_rod"
    d["links"][0]["actuator"] = {"rotor_inertia": 2e-6, "gear_ratio": 10}
    d["links"][0]["friction"] = {"viscous": 0.004}
    model = load_robot(_write(tmp_path, d))
    a, m, g, Fv = 0.3, 0.5, 9.81, 0.004
    I = m * a**2 / 3 + 100 * 2e-6
    w2, sigma = (m * g * a / 2) / I, Fv / (2 * I)
    period = 2 * PI / np.sqrt(w2 - sigma**2)
    sim = simulate(model, [0.01], [0.0], 3 * period, 0.0005, integrator="rk45", rtol=1e-11, atol=1e-14)
    q = sim.q[:, 0]
    k = np.nonzero((q[:-1] > 0) & (q[1:] <= 0))[0]
    crossings = sim.t[k] + q[k] / (q[k] - q[k + 1]) * (sim.t[k + 1] - sim.t[k])
    assert abs(np.mean(np.diff(crossings)) / period - 1) < 1e-4
    analytic = 0.01 * np.exp(-sigma * sim.t) * (np.cos(np.sqrt(w2 - sigma**2) * sim.t) + sigma / np.sqrt(w2 - sigma**2) * np.sin(np.sqrt(w2 - sigma**2) * sim.t))
    assert np.max(np.abs(q - analytic)) < 1e-6  # linearisation error ~ θ0³
    E = sim.energy[:, 0]
    assert np.all(np.diff(E) < 1e-15)  # friction only dissipates


def test_energy_balance_with_viscous_friction(tmp_path):
    """PUMA free fall with viscous friction on every joint: E(0) − E(t) = ∫ q̇ᵀ F_v q̇ dt (trapezoid, 1e-4)."""
    from eomgen import load_robot
    from eomgen.simulate import simulate

    d = _raw("saha_puma")
    d["name"] = "puma_damped"
    Fv = [2.0, 3.0, 1.5, 0.1, 0.1, 0.05]
    for link, f in zip(d["links"], Fv):
        link["friction"] = {"viscous": f}
        link["actuator"] = {"rotor_inertia": 1e-4, "gear_ratio": 60}
    model = load_robot(_write(tmp_path, d))
    sim = simulate(model, np.zeros(6), np.zeros(6), 1.0, 0.002, rtol=1e-10, atol=1e-12)
    E = sim.energy[:, 0]
    power = (sim.qd**2 * np.array(Fv)).sum(axis=1)
    dissipated = np.concatenate([[0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(sim.t))])
    assert dissipated[-1] > 1.0  # joules: not a vacuous test
    np.testing.assert_allclose(E[0] - E, dissipated, atol=1e-4 * dissipated[-1])


def test_run_checks_pass_with_drives(rrp):
    """`eomgen check` logic (reference, Lagrange, skew, power balance with friction) on the actuated arm."""
    from eomgen.checks.suite import run_checks

    results = run_checks(rrp, samples=3)
    assert all(r.passed for r in results), [(r.name, r.error) for r in results if not r.passed]


def test_defaults_change_nothing():
    """A robot file without actuator/friction fields has all-zero drives (and the textbook oracles still hold)."""
    model = shipped_model("saha_puma")
    for b in model.bodies:
        d = b.joint.drive
        assert (d.armature, d.viscous, d.coulomb, d.smoothing) == (0, 0, 0, 0)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("actuator", {"rotor_inertia": -1.0}, "actuator.rotor_inertia': expected a value >= 0"),
        ("friction", {"viscous": 1, "stiction": 2}, "unknown key(s) stiction"),
        ("friction", [1, 2], "expected a mapping with keys viscous, coulomb, smoothing"),
        ("friction", {"coulomb": "nope"}, "friction.coulomb"),
    ],
)
def test_bad_drive_fields_name_file_link_field(tmp_path, field, value, message):
    from eomgen import load_robot
    from eomgen.errors import RobotFileError

    d = _raw("saha_planar3r")
    d["links"][1][field] = value
    path = _write(tmp_path, d)
    with pytest.raises(RobotFileError) as err:
        load_robot(path)
    text = str(err.value)
    assert str(path) in text and "link 2" in text and message in text
