"""docs/api.md is executable: its examples run as doctests against the public API, from a folder holding the
repository's robots/ (the examples write into out/ there)."""

from __future__ import annotations

import doctest
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_api_examples_run(tmp_path, monkeypatch):
    (tmp_path / "robots").symlink_to(ROOT / "robots")
    monkeypatch.setenv("EOMGEN_CACHE_DIR", str(tmp_path / "cache"))  # compiled_module's libraries
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        result = doctest.testfile(str(ROOT / "docs" / "api.md"), module_relative=False, report=True,
                                  optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    finally:
        os.chdir(cwd)
    assert result.attempted >= 20, result
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples in docs/api.md failed (see above)"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [".eomgen-manifest.json", "ur5.c", "ur5.h"]


def test_public_names_are_exported():
    import eomgen

    for name in ("load_robot", "derive", "DeriveOptions", "Derivation", "generate", "numpy_module", "compiled_module", "casadi_functions",
                 "check", "available_targets", "QUANTITIES", "RobotModel", "EomgenError", "RobotFileError"):
        assert name in eomgen.__all__ and hasattr(eomgen, name), name
