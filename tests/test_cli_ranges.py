"""Times, steps, states and sample counts from the command line are validated: a clear one-line error
(exit 2) instead of meaningless output, -inf, minutes of work or gigabytes of memory."""

from __future__ import annotations

from pathlib import Path

import pytest

from eomgen.cli import main

ROBOT = str(Path(__file__).resolve().parents[1] / "robots" / "saha_planar2r.yaml")


@pytest.mark.parametrize("argv, message", [
    (["simulate", ROBOT, "--q0", "1e308,0"], "--q0: expected finite values of magnitude at most 1e+06"),
    (["simulate", ROBOT, "--q0", "0,0", "--qd0", "0,1e9"], "--qd0: expected finite values"),
    (["simulate", ROBOT, "--q0", "0,0", "--T", "1e9"], "--T: expected a duration from 1e-06 to 1e+06 s"),
    (["simulate", ROBOT, "--q0", "0,0", "--T", "100", "--dt", "1e-6"], "--T/--dt: 1e+08 samples requested"),
    (["simulate", ROBOT, "--q0", "0,0", "--rtol", "0"], "--rtol/--atol"),
    (["torques", ROBOT, "--q0", "0,0", "--qT", "1,1", "--T", "1e-300"], "--T: expected a duration"),
    (["torques", ROBOT, "--q0", "0,0", "--qT", "1,1", "--T", "1", "--dt", "2"], "--dt: expected a positive time step"),
    (["torques", ROBOT, "--q0", "0,0", "--qT", "nan,1"], "--qT: expected comma-separated numbers"),
    (["check", ROBOT, "--samples", "0"], "--samples: expected a whole number of random states from 1 to 10000"),
])
def test_out_of_range_is_one_line_exit_2(argv, message, capsys):
    assert main(argv + ["--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("eomgen") and ": error: " in err[0] and message in err[0], err
