"""``all_dynamics``: M, C and g from one shared pass, (2n + 1) x n stacked [M; C; gᵀ].

Its values are compared with the numeric reference (independent of the derivation), its layout with the
documented stacking, and its cost with the three separate functions (the point of the shared pass).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eomgen.checks.suite import random_states, rel_error
from eomgen.checks.reference import ReferenceDynamics
from eomgen import derive, numpy_module
from eomgen.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


@pytest.mark.parametrize("robot", ["ur5.urdf", "saha_puma.yaml", "khatib_rr.yaml"])
def test_all_dynamics_is_m_c_g_stacked(robot):
    model = load_robot(ROBOTS / robot)
    mod = numpy_module(model, numeric=True, names=["all_dynamics"])
    ref = ReferenceDynamics(model)
    n = model.dof
    q, qd, _, _ = random_states(n, 4, 3)
    batch = mod.all_dynamics(q, qd)
    assert batch.shape == (4, 2 * n + 1, n)
    for s in range(4):
        got = mod.all_dynamics(q[s], qd[s])
        assert rel_error(got[:n], ref.mass_matrix(q[s])) < 1e-10
        assert rel_error(got[n:2 * n], ref.coriolis_matrix(q[s], qd[s])) < 1e-10
        assert rel_error(got[2 * n], ref.gravity_torque(q[s])) < 1e-10
        np.testing.assert_allclose(batch[s], got, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("robot", ["ur5.urdf", "saha_puma.yaml", "panda_arm.urdf"])
def test_shared_pass_is_cheaper_than_three_calls(robot):
    routines = derive(load_robot(ROBOTS / robot), numeric=True).routines()
    ops = {r.name: r.op_count() for r in routines}
    separate = ops["mass_matrix"] + ops["coriolis_matrix"] + ops["gravity"]
    assert ops["all_dynamics"].total < 0.95 * separate.total
    assert ops["all_dynamics"].trig <= max(ops[k].trig for k in ("mass_matrix", "coriolis_matrix", "gravity"))
