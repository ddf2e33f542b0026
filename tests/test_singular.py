"""A robot whose mass matrix is singular at every q (a joint that moves no inertia) gets a clear error for its
forward dynamics instead of code that returns NaN; the other functions can still be generated."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import eomgen
from eomgen.checks.reference import ReferenceDynamics
from eomgen.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _massless_tip(tmp_path, rotor=None):
    data = yaml.safe_load((ROOT / "robots" / "saha_planar3r.yaml").read_text())
    data["name"] = "massless_tip"
    data["parameters"]["m3"] = 0.0  # link 3: no mass, and its inertia m3 a3^2/12 vanishes with it
    if rotor:
        data["links"][2]["actuator"] = {"rotor_inertia": rotor, "gear_ratio": 10}
    path = tmp_path / "massless_tip.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_forward_dynamics_of_a_singular_robot_is_refused(tmp_path, capsys):
    path = _massless_tip(tmp_path)
    q = np.array([0.1, 0.2, 0.3])
    assert np.linalg.matrix_rank(ReferenceDynamics(eomgen.load_robot(path)).mass_matrix(q)) == 2  # the oracle
    with pytest.raises(eomgen.EomgenError, match="singular for every q: joint"):
        eomgen.generate(path, "c")
    assert main(["generate", str(path), "--target", "c", "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "massless_tip.yaml" in err[0] and "forward dynamics does not exist" in err[0]
    assert not (tmp_path / "out").exists()
    # without forward dynamics the rest is fine
    assert main(["generate", str(path), "--target", "numpy", "--out", str(tmp_path / "out"), "--quiet",
                 "--quantities", "mass_matrix,gravity"]) == 0
    mod = eomgen.numpy_module(path, names=["mass_matrix"])
    np.testing.assert_allclose(mod.mass_matrix(q, mod.DEFAULT_PARAMETERS), ReferenceDynamics(eomgen.load_robot(path)).mass_matrix(q),
                               rtol=1e-12, atol=1e-12)


def test_a_rotor_makes_it_regular(tmp_path):
    files = eomgen.generate(_massless_tip(tmp_path, rotor=1e-5), "c")
    assert "forward_dynamics" in files["massless_tip.h"]
