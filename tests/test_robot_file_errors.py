"""Bad robot files: one clear error naming file, link and field; the CLI exits non-zero without a traceback."""

from __future__ import annotations

import textwrap

import pytest

from eomgen import RobotFileError, load_robot
from eomgen.cli import main

GOOD = """\
name: two_link
convention: standard
parameters:
  l1: 0.3
links:
  - name: shoulder
    joint: revolute
    a: l1
    mass: 1.0
    com: ["-l1/2", 0, 0]
    inertia: {ixx: 0.001, iyy: 0.01, izz: 0.01}
  - name: elbow
    joint: revolute
    a: 0.25
    mass: 0.5
    com: [-0.1, 0, 0]
    inertia: {ixx: 0.0005, iyy: 0.004, izz: 0.004}
"""


def write(tmp_path, text, name="robot.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def replace_in_elbow(old, new):
    head, elbow = GOOD.split("  - name: elbow\n")
    assert old in elbow, old
    return head + "  - name: elbow\n" + elbow.replace(old, new)


CASES = {
    # case: (file text, pieces the message must contain)
    "wrong type": (replace_in_elbow("a: 0.25", "a: [1, 2]"), ["link 2 (elbow)", "field 'a'", "expected a number"]),
    "missing mass": (replace_in_elbow("    mass: 0.5\n", ""), ["link 2 (elbow)", "field 'mass'", "missing"]),
    "negative mass": (replace_in_elbow("mass: 0.5", "mass: -0.5"), ["link 2 (elbow)", "field 'mass'", "non-negative"]),
    "non-symmetric inertia": (
        replace_in_elbow(
            "inertia: {ixx: 0.0005, iyy: 0.004, izz: 0.004}",
            "inertia: [[0.004, 0.001, 0], [0.002, 0.004, 0], [0, 0, 0.004]]",
        ),
        ["link 2 (elbow)", "field 'inertia'", "not symmetric"],
    ),
    "negative principal moment": (
        replace_in_elbow("ixx: 0.0005", "ixx: -0.0005"),
        ["link 2 (elbow)", "field 'inertia'", "negative"],
    ),
    "triangle inequality": (
        replace_in_elbow("ixx: 0.0005, iyy: 0.004, izz: 0.004", "ixx: 0.01, iyy: 0.004, izz: 0.004"),
        ["link 2 (elbow)", "field 'inertia'", "triangle inequality"],
    ),
    "unknown link key": (replace_in_elbow("mass: 0.5", "mass: 0.5\n    colour: red"), ["link 2 (elbow)", "unknown key(s) colour"]),
    "unknown top-level key": (GOOD + "frobnicate: 1\n", ["unknown key(s) frobnicate"]),
    "unknown joint type": (replace_in_elbow("joint: revolute", "joint: spherical"), ["link 2 (elbow)", "field 'joint'", "spherical"]),
    "undefined parameter": (replace_in_elbow("a: 0.25", "a: l2"), ["link 2 (elbow)", "field 'a'", "unknown name 'l2'"]),
    "code injection": (
        replace_in_elbow("a: 0.25", "a: \"__import__('os').system('true')\""),
        ["link 2 (elbow)", "field 'a'", "not an allowed expression"],
    ),
    "attribute access": (replace_in_elbow("a: 0.25", "a: \"l1.real\""), ["field 'a'", "not an allowed expression"]),
    "unknown function": (replace_in_elbow("a: 0.25", "a: \"exp(1)\""), ["field 'a'", "not an allowed expression"]),
    "bad convention": (GOOD.replace("convention: standard", "convention: craig"), ["field 'convention'", "standard, modified"]),
    "bad name": (GOOD.replace("name: two_link", "name: 2link"), ["field 'name'", "identifier"]),
    "reserved parameter": (GOOD.replace("  l1: 0.3", "  l1: 0.3\n  q1: 0.1"), ["field 'parameters.q1'", "reserved"]),
    "non-numeric parameter default": (GOOD.replace("  l1: 0.3", "  l1: abc"), ["field 'parameters.l1'", "numeric default"]),
    "no links": ("name: empty\nlinks: []\n", ["field 'links'", "non-empty"]),
    "wrong com length": (replace_in_elbow("com: [-0.1, 0, 0]", "com: [-0.1, 0]"), ["link 2 (elbow)", "field 'com'", "list of 3"]),
    "bad gravity": (GOOD + "gravity: [0, 0]\n", ["field 'gravity'", "list of 3"]),
    "bad tool": (GOOD + "tool: {xyz: [0, 0, 1], scale: 2}\n", ["field 'tool'", "xyz and rpy"]),
    "not yaml": ("name: [unclosed\n", ["not valid YAML", "line"]),
    "not a mapping": ("- 1\n- 2\n", ["mapping at the top level"]),
    "division by zero": (replace_in_elbow("a: 0.25", "a: \"1/0\""), ["field 'a'", "division by zero"]),
}


def test_good_file_loads(tmp_path):
    model = load_robot(write(tmp_path, GOOD))
    assert model.dof == 2 and [b.name for b in model.bodies] == ["shoulder", "elbow"]


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_file_gives_one_clear_error(tmp_path, case):
    text, pieces = CASES[case]
    path = write(tmp_path, text)
    with pytest.raises(RobotFileError) as info:
        load_robot(path)
    message = str(info.value)
    assert message.startswith(str(path)), message
    for piece in pieces:
        assert piece in message, (piece, message)


@pytest.mark.parametrize("case", ["missing mass", "code injection", "triangle inequality", "not yaml"])
@pytest.mark.parametrize("command", ["generate", "check", "info"])
def test_cli_reports_bad_file_without_traceback(tmp_path, capsys, case, command):
    path = write(tmp_path, CASES[case][0])
    extra = ["--target", "numpy", "--out", str(tmp_path / "out")] if command == "generate" else []
    code = main([command, str(path), "--quiet", *extra])
    err = capsys.readouterr().err
    assert code != 0
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("eomgen: error: ") and str(path) in lines[0]
    assert not (tmp_path / "out").exists()


def test_missing_file_and_unknown_suffix(tmp_path, capsys):
    assert main(["info", str(tmp_path / "nope.yaml"), "--quiet"]) == 2
    assert "no such file" in capsys.readouterr().err
    other = tmp_path / "robot.txt"
    other.write_text("x")
    assert main(["info", str(other), "--quiet"]) == 2
    assert "unknown file type '.txt'" in capsys.readouterr().err


def test_injection_payload_is_never_executed(tmp_path, monkeypatch):
    import os

    calls = []
    monkeypatch.setattr(os, "system", lambda *a: calls.append(a) or 0)
    path = write(tmp_path, CASES["code injection"][0])
    with pytest.raises(RobotFileError):
        load_robot(path)
    assert calls == []
