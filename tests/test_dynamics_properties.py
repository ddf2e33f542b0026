"""Property tests on random robots (1–7 DOF, both DH conventions, prismatic joints).

Every path — generated NumPy code of the Newton–Euler derivation, the explicit Lagrange derivation — is compared
with the independent numeric reference; physical properties are checked on the generated code.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eomgen.checks.suite import call, random_states, reference_values, rel_error
from eomgen import numpy_module
from eomgen.checks.reference import ReferenceDynamics
from eomgen.robot.random_robot import random_dh_robot
from eomgen.quantities import DEFAULT_QUANTITIES as QUANTITIES

robots = st.tuples(
    st.integers(0, 10_000),  # seed
    st.integers(1, 7),  # DOF
    st.sampled_from(["standard", "modified"]),
    st.sampled_from([0.0, 0.3, 0.7]),  # probability of a prismatic joint
)
SETTINGS = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)


def compare_all(module, model, samples=3, seed=0):
    ref = ReferenceDynamics(model)
    q, qd, qdd, tau = random_states(model.dof, samples, seed)
    for s in range(samples):
        expected = reference_values(ref, q[s], qd[s], qdd[s], tau[s])
        for name in QUANTITIES:
            got = call(module, name, q[s], qd[s], qdd[s], tau[s])
            assert rel_error(got, expected[name]) < 1e-10, (name, model.name)


@SETTINGS
@given(robots)
def test_newton_euler_code_matches_reference(robot):
    seed, dof, convention, prismatic = robot
    model = random_dh_robot(seed, dof, convention, prismatic)
    compare_all(numpy_module(model, "newton_euler"), model)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(st.tuples(st.integers(0, 10_000), st.integers(1, 3), st.sampled_from(["standard", "modified"]), st.just(0.4)))
def test_lagrange_matches_reference(robot):
    seed, dof, convention, prismatic = robot
    model = random_dh_robot(seed, dof, convention, prismatic)
    compare_all(numpy_module(model, "lagrange"), model, samples=2)


def test_lagrange_four_dof():
    model = random_dh_robot(4, 4, "modified", 0.3)
    compare_all(numpy_module(model, "lagrange"), model, samples=2)


@SETTINGS
@given(robots)
def test_physical_properties(robot):
    """M symmetric positive definite, Mdot - 2C skew, power balance d/dt(T + V) = qd . tau."""
    seed, dof, convention, prismatic = robot
    model = random_dh_robot(seed, dof, convention, prismatic)
    mod = numpy_module(model)
    ref = ReferenceDynamics(model)
    q, qd, qdd, _ = random_states(dof, 2, seed)
    h = 1e-6
    for s in range(2):
        M = mod.mass_matrix(q[s])
        assert np.array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0
        Mdot = (mod.mass_matrix(q[s] + h * qd[s]) - mod.mass_matrix(q[s] - h * qd[s])) / (2 * h)
        S = Mdot - 2 * mod.coriolis_matrix(q[s], qd[s])
        assert np.abs(S + S.T).max() < 1e-6 * max(1, np.abs(Mdot).max())
        tau = mod.inverse_dynamics(q[s], qd[s], qdd[s])

        def energy(t):
            qt, qdt = q[s] + qd[s] * t + 0.5 * qdd[s] * t * t, qd[s] + qdd[s] * t
            return 0.5 * qdt @ mod.mass_matrix(qt) @ qdt + ref.potential_energy(qt)

        power = (energy(h) - energy(-h)) / (2 * h)
        assert abs(power - qd[s] @ tau) < 1e-6 * max(1, abs(qd[s] @ tau))
        # forward dynamics inverts inverse dynamics
        np.testing.assert_allclose(mod.forward_dynamics(q[s], qd[s], tau), qdd[s], rtol=1e-8, atol=1e-8)
        # C(q, 0) = 0 and gravity = inverse dynamics at rest
        assert np.abs(mod.coriolis_matrix(q[s], np.zeros(dof))).max() == 0
        np.testing.assert_allclose(mod.gravity(q[s]), mod.inverse_dynamics(q[s], 0 * q[s], 0 * q[s]), atol=1e-12)
