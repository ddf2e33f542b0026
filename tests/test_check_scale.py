"""``eomgen check`` is scale-aware: every error is relative to the size of the compared quantity on that robot.

A robot of 0.1 mg links and 0.1 mm lengths passes (absolute tolerances reported false failures), and a mass
matrix twice too large is caught on it (an absolute error of ~1e-16 slipped under an absolute 1e-9)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

import eomgen
from eomgen.pipeline import clear_cache
from eomgen.symbolic.derive import Equations

ROOT = Path(__file__).resolve().parents[1]


def _scaled_planar3r(tmp_path, length, mass):
    data = yaml.safe_load((ROOT / "robots" / "saha_planar3r.yaml").read_text())
    for k in (1, 2, 3):
        data["parameters"][f"a{k}"] *= length
        data["parameters"][f"m{k}"] *= mass
    data["name"] = "tiny_planar3r"
    path = tmp_path / "tiny_planar3r.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize("length, mass", [(1e-4, 1e-7), (1.0, 1.0), (30.0, 1e4)])
def test_check_passes_at_any_scale(tmp_path, length, mass):
    report = eomgen.check(_scaled_planar3r(tmp_path, length, mass), samples=3)
    assert report.ok, str(report)


def test_check_sees_a_doubled_mass_matrix_on_a_tiny_robot(tmp_path, monkeypatch):
    path = _scaled_planar3r(tmp_path, 1e-4, 1e-7)
    original = Equations.program

    def doubled(self, name, variant=None):
        assignments, out = original(self, name, variant)
        return (assignments, 2 * out) if name == "mass_matrix" else (assignments, out)

    monkeypatch.setattr(Equations, "program", doubled)
    clear_cache()
    try:
        report = eomgen.check(path, samples=3)
    finally:
        clear_cache()
    failed = {r.name for r in report.failed}
    assert "mass_matrix: newton_euler vs reference" in failed and "mass_matrix: lagrange vs reference" in failed
    worst = next(r for r in report.results if r.name == "mass_matrix: newton_euler vs reference")
    assert worst.error == pytest.approx(1.0, rel=1e-6)  # max|2M - M| / max|M|
