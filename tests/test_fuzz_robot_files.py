"""Fuzzing DH YAML robot files: valid random robots (``random_dh_data``), mutated with dropped, duplicated and
retyped fields, hostile strings, huge numbers, NaN, expression towers, deep nesting, numerically-zero
denominators, hostile names and YAML anchors/aliases.

Every case must either load and generate a NumPy module whose gravity vector and mass matrix match the
numeric reference (relative 1e-9 of the scale), or fail with an ``EomgenError`` whose message is one line and
names the file. Any other exception, or a case running longer than ``CASE_SECONDS``, fails the test.
Derandomized, so CI sees the same cases every run."""

from __future__ import annotations

import copy
import signal
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eomgen
from eomgen.checks.reference import ReferenceDynamics
from eomgen.errors import EomgenError
from eomgen.robot.random_robot import random_dh_data

CASE_SECONDS = 10
LINK_FIELDS = ("joint", "a", "alpha", "d", "theta", "mass", "com", "inertia", "name", "actuator", "friction")
TOP_FIELDS = ("name", "convention", "gravity", "links", "tool", "parameters")

HOSTILE_VALUES = [
    None, True, [], [1, 2], {"a": 1}, "", "abc", "nan", float("nan"), float("inf"), -float("inf"), 10**400,
    10**29, 1e200, -1e300, 1e-300, "1e400", "2**2**2**30", "9**9**9", "((((9**64)**64)**64)**64)",
    "(" * 60 + "1" + ")" * 60, "(" * 300 + "1" + ")" * 300, "-" * 999 + "1", "sin(" * 55 + "1" + ")" * 55,
    "1/(cos(1)**2 + sin(1)**2 - 1)", "1/(1 - 1)", "sqrt(-1)", "sqrt(-2)*sqrt(-2)", "(-8)**(1/3)", "1/0", "0**-1",
    "__import__('os').system('true')", "a.real", "lambda: 1", "1j", "x" * 2000, "1" * 40, "2**0.5", "2**pi",
    "pi/2", "0.1", 0, -1, 0.25, "sqrt(2)/2", "cos(pi/3)", "p1", "p1/2", "sqrt(p1)", "1/(p1 - p1)", "p1**64",
    "rev\nolute", "revolute", "prismatic", "standard", "modified",
]
HOSTILE_NAMES = [
    "r2\n", "a\"b", "*/", "x" * 100, "ok_name", "q1", "pi", "'''", "\u202e", "a b", "1abc", "_x", "name\r", "class",
    "r" * 63,
]
VALID_VARIANTS = [  # value -> an equal value, written differently
    lambda v: f"({v})*1", lambda v: f"{v} + 0", lambda v: f"2*({v})/2", lambda v: f"({v}) + sin(0)",
]
RAW_SUFFIXES = [  # text appended to the dumped YAML
    "name: dup\n", "x: &a [1, 2]\n", "links: []\n", "tool: *t\n", "<<: {name: m}\n", "description: [" * 40 + "]" * 40 + "\n",
    "\t- bad\n", "gravity: [0, 0, -9.81]\n", "description: \"\\x01\"\n", "'\u00ff': 1\n",
]


class _NoAliasDumper(yaml.SafeDumper):
    """Writes shared objects out instead of as anchors (robot files refuse anchors and aliases)."""

    def ignore_aliases(self, data):
        return True


class _Timeout(Exception):
    pass


def _alarm(*_):
    raise _Timeout


def _scalar_fields(data):
    """(container, key) of every scalar-ish field of the robot mapping."""
    out = [(data, k) for k in data if k != "links"]
    for row in data["links"]:
        out += [(row, k) for k in row]
        for k in ("com", "inertia"):
            sub = row.get(k)
            if isinstance(sub, list):
                out += [(sub, i) for i in range(len(sub))]
            elif isinstance(sub, dict):
                out += [(sub, i) for i in sub]
    for k in ("gravity",):
        if isinstance(data.get(k), list):
            out += [(data[k], i) for i in range(len(data[k]))]
    return out


@st.composite
def robot_files(draw):
    """(YAML text, whether the file is an unmodified or equal-value valid robot)."""
    data = random_dh_data(draw(st.integers(0, 10_000)), draw(st.integers(1, 3)),
                          draw(st.sampled_from(["standard", "modified"])))
    valid = True
    if draw(st.integers(0, 2)) == 0:
        benign = [0.3, 2, "pi/4", "sqrt(2)"]
        default = draw(st.sampled_from(benign)) if draw(st.booleans()) else draw(st.sampled_from(HOSTILE_VALUES))
        data["parameters"] = {"p1": default}
        valid = valid and any(default is b for b in benign)
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["drop", "retype", "retype", "retype", "variant", "variant", "name", "link_name",
                                     "duplicate", "drive"]))
        fields = _scalar_fields(data)
        container, key = draw(st.sampled_from(fields))
        if kind == "drop":
            if isinstance(container, dict):
                del container[key]
                valid = False
        elif kind == "retype":
            container[key] = copy.deepcopy(draw(st.sampled_from(HOSTILE_VALUES)))
            valid = False
        elif kind == "variant":
            value = container[key]
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                container[key] = draw(st.sampled_from(VALID_VARIANTS))(repr(float(value)))
        elif kind == "name":
            data["name"] = draw(st.sampled_from(HOSTILE_NAMES))
            valid = False
        elif kind == "link_name":
            data["links"][0]["name"] = draw(st.sampled_from(HOSTILE_NAMES))  # link names are free text
        elif kind == "duplicate":
            data["links"].append(copy.deepcopy(data["links"][-1]))  # a longer, still valid chain
        elif kind == "drive":
            data["links"][0]["actuator"] = {"rotor_inertia": draw(st.sampled_from([1e-5, -1, "nan", 1e12])),
                                            "gear_ratio": draw(st.sampled_from([100, 0, 1e7]))}
            valid = False
    text = yaml.dump(data, Dumper=_NoAliasDumper, sort_keys=False, allow_unicode=draw(st.booleans()))
    if draw(st.integers(0, 4)) == 0:
        text += draw(st.sampled_from(RAW_SUFFIXES))
        valid = False
    return text, valid


def _run_case(path: Path):
    """None on success (values checked), else the EomgenError."""
    try:
        model = eomgen.load_robot(path)
        mod = eomgen.numpy_module(model, numeric=True, names=["gravity", "mass_matrix"])
    except EomgenError as exc:
        return exc
    ref = ReferenceDynamics(model)
    q = np.linspace(-0.7, 0.9, model.dof)
    for got, want in ((mod.gravity(q), ref.gravity_torque(q)), (mod.mass_matrix(q), ref.mass_matrix(q))):
        scale = max(1.0, float(np.max(np.abs(want))))
        assert np.all(np.isfinite(got)), got
        assert np.max(np.abs(np.asarray(got) - want)) <= 1e-9 * scale, (got, want)
    return None


@settings(derandomize=True, max_examples=150, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(robot_files())
def test_fuzzed_robot_files_succeed_or_fail_cleanly(case):
    text, valid = case
    with tempfile.TemporaryDirectory() as folder:
        error = _check_outcome(text, Path(folder), "fuzz robot.yaml")
    assert error is None or not valid, f"a valid robot was refused: {error}\n{text}"


def _check_outcome(text: str, folder: Path, name: str = "robot.yaml"):
    """Run one case under the alarm; an error must be one line naming the file. Returns the error or None."""
    path = folder / name
    path.write_text(text, encoding="utf-8")
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_SECONDS)
    try:
        error = _run_case(path)
    except _Timeout:
        pytest.fail(f"case ran longer than {CASE_SECONDS} s:\n{text[:2000]}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    if error is not None:
        message = str(error)
        assert "\n" not in message and "\r" not in message and str(path) in message, message
    return error


FIELDS = {
    "a": lambda d, v: d["links"][0].__setitem__("a", v),
    "mass": lambda d, v: d["links"][0].__setitem__("mass", v),
    "com[0]": lambda d, v: d["links"][0]["com"].__setitem__(0, v),
    "inertia.ixx": lambda d, v: d["links"][0]["inertia"].__setitem__("ixx", v),
    "gravity[2]": lambda d, v: d["gravity"].__setitem__(2, v),
    "parameters.p1": lambda d, v: d.__setitem__("parameters", {"p1": v}),
}


@pytest.mark.parametrize("field", sorted(FIELDS))
def test_every_hostile_value_in_every_field(tmp_path, field):
    """Each hostile value in each kind of field (a one-link robot; p1 defined where it is used)."""
    for value in HOSTILE_VALUES:
        data = random_dh_data(7, 1)
        data["parameters"] = {"p1": 0.3}
        FIELDS[field](data, copy.deepcopy(value))
        _check_outcome(yaml.dump(data, Dumper=_NoAliasDumper, sort_keys=False), tmp_path)
