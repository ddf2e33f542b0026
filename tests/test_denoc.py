"""Saha's DeNOC derivation (*Introduction to Robotics*, ch. 9) against the independent NumPy reference.

`derive(robot, method="denoc")`: the generalized inertia matrix N_dᵀ M̃ N_d (eq. 9.15b), the recursive DeNOC
inverse dynamics (Section 9.3, eqs. 9.32-9.35), gravity and the forward dynamics built on them, for the PUMA
and the Stanford arm (a prismatic joint: p_i = (0, e_i), eq. 9.5b) as generated NumPy code, compared with the
reference RNEA/CRBA of eomgen/checks/reference.py. The planar closed forms (eq. 9.42) are tested, as printed,
in tests/test_equations.py; `eomgen check` compares DeNOC with Newton–Euler on every robot it checks.
"""

from __future__ import annotations

import numpy as np
import pytest

import eomgen
from conftest import shipped_model
from eomgen.checks.reference import ReferenceDynamics


@pytest.mark.parametrize("stem, names", [
    ("saha_puma", ["mass_matrix", "gravity", "inverse_dynamics", "forward_dynamics"]),
    ("saha_stanford", ["mass_matrix", "inverse_dynamics"]),  # the prismatic joint: M and the recursion
])
def test_denoc_matches_the_reference(stem, names):
    model = shipped_model(stem)
    mod = eomgen.numpy_module(model, "denoc", numeric=True, names=names)
    ref = ReferenceDynamics(model.numeric())
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd, qdd, tau = (rng.uniform(-1.5, 1.5, model.dof) for _ in range(4))
        M = ref.mass_matrix(q)
        scale = np.abs(M).max()
        np.testing.assert_allclose(mod.mass_matrix(q), M, rtol=0, atol=1e-11 * scale)
        want = ref.rnea(q, qd, qdd)
        np.testing.assert_allclose(mod.inverse_dynamics(q, qd, qdd), want, rtol=0, atol=1e-11 * max(1, np.abs(want).max()))
        if "gravity" in names:
            g = ref.gravity_torque(q)
            np.testing.assert_allclose(mod.gravity(q), g, rtol=0, atol=1e-11 * max(1, np.abs(g).max()))
            want = ref.forward_dynamics(q, qd, tau)
            np.testing.assert_allclose(mod.forward_dynamics(q, qd, tau), want, rtol=1e-9, atol=1e-9)


def test_denoc_is_a_method_of_the_pipeline_and_check():
    from eomgen.symbolic.derive import METHODS

    assert "denoc" in METHODS
    report = eomgen.check(shipped_model("khatib_rp"), samples=2)
    names = [r.name for r in report.results]
    assert "all quantities: newton_euler vs denoc" in names and "inverse_dynamics: denoc vs reference" in names
    assert report.ok, str(report)
