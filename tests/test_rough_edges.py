"""The rough edges of issue 16: each one is a behaviour a test here pins down.

Oracles: Pinocchio (``pin``) for URDF dynamics, Python's own float parsing/``repr`` for number formatting,
the file's own numbers for CSV round trips, hand-built inputs for the one-line errors.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from eomgen import load_robot
from eomgen.checks.reference import ReferenceDynamics
from eomgen.cli import main
from eomgen.errors import EomgenWarning, RobotFileError

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
TIAGO = DATA / "tiago_antenna.urdf"


# ------------------------------------------------------------------ URDF inertias: chain only, round-off
def _pin_mass_matrix(path, q):
    pin = pytest.importorskip("pinocchio")
    pmodel = pin.buildModelFromUrdf(str(path))
    return pin.crba(pmodel, pmodel.createData(), np.asarray(q, dtype=float))


def test_non_physical_link_off_the_chain_is_not_validated():
    """Tiago's base_antenna_left_link has a principal moment of -3.5e-8; it is rigidly attached to the base
    (and dropped entirely with --base torso_lift_link), so it never enters the model and must not stop it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EomgenWarning)  # the "ignoring links" notice
        full = load_robot(TIAGO)
        arm = load_robot(TIAGO, base="torso_lift_link")
    assert [b.joint.name for b in full.bodies] == ["torso_lift_joint", "arm_1_joint", "arm_2_joint"]
    assert [b.joint.name for b in arm.bodies] == ["arm_1_joint", "arm_2_joint"]
    q = [0.1, 0.7, -0.4]
    M = ReferenceDynamics(full).mass_matrix(q)
    assert np.abs(M - _pin_mass_matrix(TIAGO, q)).max() < 1e-9


def test_non_physical_link_on_the_chain_is_still_an_error(tmp_path):
    text = TIAGO.read_text().replace('<parent link="base_link"/><child link="base_antenna_left_link"/>',
                                     '<parent link="arm_2_link"/><child link="base_antenna_left_link"/>')
    path = tmp_path / "antenna_on_arm.urdf"
    path.write_text(text)
    with pytest.raises(RobotFileError, match=r"link 'base_antenna_left_link': field 'inertial/inertia': not physical: "
                                             r".*negative"):
        load_robot(path, base="torso_lift_link", tip="arm_2_link")


def _one_link(tmp_path, ixx, iyy, izz):
    path = tmp_path / "one.urdf"
    path.write_text(
        '<robot name="one"><link name="a"/><link name="b"><inertial><origin xyz="0 0 0" rpy="0 0 0"/>'
        f'<mass value="1"/><inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/></inertial></link>'
        '<joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>')
    return path


@pytest.mark.parametrize("ixx, iyy, izz", [
    (0.01, 0.01, -1e-8),          # a thin rod's zero moment printed as -1e-8: 1e-6 of the scale
    (0.005, 0.005, 0.0100001),    # a thin disc's izz = ixx + iyy, rounded up in the last digit
])
def test_round_off_sized_violation_is_a_warning(tmp_path, ixx, iyy, izz):
    with pytest.warns(EomgenWarning, match=r"one.urdf: link 'b': .*accepted as round-off"):
        model = load_robot(_one_link(tmp_path, ixx, iyy, izz))
    I = np.array(model.bodies[0].inertial.inertia.evalf(), dtype=float)
    assert np.abs(I - np.diag([ixx, iyy, izz])).max() < 1e-15  # kept as written


@pytest.mark.parametrize("ixx, iyy, izz, what", [
    (0.01, 0.01, -1e-4, "negative"),
    (0.005, 0.005, 0.0101, "triangle inequality"),
])
def test_larger_violation_is_an_error(tmp_path, ixx, iyy, izz, what):
    with pytest.raises(RobotFileError, match=f"link 'b': field 'inertial/inertia': not physical: .*{what}"):
        load_robot(_one_link(tmp_path, ixx, iyy, izz))


def test_exactly_physical_inertia_gives_no_warning(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", EomgenWarning)
        load_robot(_one_link(tmp_path, 0.005, 0.005, 0.01))
