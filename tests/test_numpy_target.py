"""The generated NumPy modules of the shipped robots: values, parameters, batches, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import ROBOT_FILES, generated_numpy, shipped_model
from eomgen.check.checks import call, random_states, reference_values, rel_error
from eomgen.check.reference import ReferenceDynamics
from eomgen.emit import Options, generate
from eomgen.symbolic import QUANTITIES

NAMES = [p.stem for p in ROBOT_FILES]


@pytest.mark.parametrize("name", NAMES)
def test_shipped_robot_matches_reference(name):
    model, mod = generated_numpy(name)
    p = np.array([float(par.default) for par in model.parameters])
    assert mod.DOF == model.dof
    assert mod.PARAMETERS == tuple(par.name for par in model.parameters)
    ref = ReferenceDynamics(model)
    q, qd, qdd, tau = random_states(model.dof, 3, 7)
    for s in range(3):
        expected = reference_values(ref, q[s], qd[s], qdd[s], tau[s])
        for quantity in QUANTITIES:
            assert rel_error(call(mod, quantity, q[s], qd[s], qdd[s], tau[s], p), expected[quantity]) < 1e-10, quantity


@pytest.mark.parametrize("name", [n for n in NAMES if shipped_model(n).parameters])
def test_parameter_vector_is_honoured(name, rng):
    """Other parameter values than the defaults give the reference's numbers at those values."""
    model, mod = generated_numpy(name)
    p0 = np.array([float(par.default) for par in model.parameters])
    p = p0 * rng.uniform(0.8, 1.25, p0.size)  # scaling keeps inertias physical
    ref = ReferenceDynamics(model, p)
    q, qd, qdd, tau = random_states(model.dof, 2, 3)
    for s in range(2):
        expected = reference_values(ref, q[s], qd[s], qdd[s], tau[s])
        for quantity in QUANTITIES:
            assert rel_error(call(mod, quantity, q[s], qd[s], qdd[s], tau[s], p), expected[quantity]) < 1e-10, quantity


def test_numeric_bakes_defaults():
    model, sym = generated_numpy("symbolic_planar3r")
    _, num = generated_numpy("symbolic_planar3r", numeric=True)
    assert num.PARAMETERS == () and len(sym.PARAMETERS) > 0
    q, qd, qdd, _ = random_states(model.dof, 2, 1)
    np.testing.assert_allclose(num.inverse_dynamics(q, qd, qdd), sym.inverse_dynamics(q, qd, qdd, sym.DEFAULT_PARAMETERS), rtol=1e-12)


def test_batches_are_vectorised(rng):
    model, mod = generated_numpy("saha_puma")
    q, qd, qdd, tau = rng.normal(size=(4, 50, model.dof))
    for quantity in QUANTITIES:
        batch = call(mod, quantity, q, qd, qdd, tau)
        single = np.array([call(mod, quantity, q[k], qd[k], qdd[k], tau[k]) for k in range(50)])
        assert batch.shape == single.shape
        # vectorised sin/cos may differ from the scalar ones in the last bit
        np.testing.assert_allclose(batch, single, rtol=1e-13, atol=1e-13)
    # any leading shape, and broadcasting of a single state against a batch
    assert mod.mass_matrix(q.reshape(5, 10, -1)).shape == (5, 10, 6, 6)
    assert mod.inverse_dynamics(q, qd[0], qdd[0]).shape == (50, 6)
    assert mod.ee_jacobian(q[0]).shape == (6, 6) and mod.ee_pose(q).shape == (50, 4, 4)


def test_wrong_input_shape_is_a_clear_error():
    _, mod = generated_numpy("saha_puma")
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 6\)"):
        mod.mass_matrix(np.zeros(5))


@pytest.mark.parametrize("name", ["khatib_rr", "saha_stanford", "symbolic_planar3r"])
def test_generation_is_deterministic(name):
    model = shipped_model(name)
    first = generate(model, "numpy", Options())
    second = generate(model, "numpy", Options())
    assert first == second


def test_generated_module_needs_only_numpy(tmp_path):
    import subprocess
    import sys

    (text,) = generate(shipped_model("saha_planar3r"), "numpy", Options(numeric=True)).values()
    (tmp_path / "arm.py").write_text(text)
    code = "import sys; import arm; print(arm.mass_matrix([0.1, 0.2, 0.3]).shape); print(sorted(m for m in sys.modules if m.startswith(('sympy', 'eomgen', 'casadi'))))"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True).stdout
    assert out.splitlines() == ["(3, 3)", "[]"]
