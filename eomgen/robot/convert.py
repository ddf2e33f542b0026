"""Conversion between robot descriptions: any model → URDF, and URDF → modified-DH YAML where it fits.

Model → URDF: one link per body (inertial at the COM, inertia about the COM in the body frame), one joint
per body whose ``<origin>`` is the joint's fixed transform with the constant offset folded in (URDF has no
offset), a base link and a ``tool`` link fixed to the last body at the end-effector frame. Revolute joints
are written ``continuous`` (a DH table has no limits); prismatic joints need a ``<limit>`` in URDF and get a
placeholder. Symbolic parameters are baked in at their defaults (URDF holds numbers only).

URDF → DH: every joint must move along z of its own frame and its origin (from the previous body frame)
must be ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, i.e. one modified-DH (Craig) row; the first joint that does not
fit is named in the error. Body frames are then DH frames, so inertial data carry over unchanged.
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import sympy as sp
import yaml

from ..errors import ConversionError
from .model import PRISMATIC, RobotModel

BASE_LINK = "base_link"
TOOL_LINK = "tool"
FIT_TOL = 1e-9  # absolute tolerance (m, and unitless for rotation entries) for a joint to fit a DH row


def _f(x) -> float:
    return float(sp.N(sp.sympify(x), 30))


def _arr(m) -> np.ndarray:
    return np.array([[_f(e) for e in row] for row in sp.Matrix(m).tolist()], dtype=float)


def fmt(v: float) -> str:
    """Shortest text that reads back as exactly the same double ("0" for zero)."""
    v = float(v)
    return "0" if v == 0 else repr(v)


def rpy_from_matrix(R) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll); at pitch = ±π/2 roll takes all the rotation."""
    R = np.asarray(R, dtype=float)
    sy = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], sy)
    if sy > 1e-12:
        return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])
    return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0


def _rodrigues(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def _unique(names):
    out, seen = [], {BASE_LINK, TOOL_LINK}
    for n in names:
        cand, k = n, 2
        while cand in seen:
            cand, k = f"{n}_{k}", k + 1
        seen.add(cand)
        out.append(cand)
    return out


def _comment(text: str) -> str:
    """An XML comment (which may not contain '--')."""
    while "--" in text:
        text = text.replace("--", "- -")
    return f"<!-- {text.rstrip('-')} -->"


def _origin_xml(R, p, indent):
    rpy = rpy_from_matrix(R)
    return f'{indent}<origin xyz="{" ".join(fmt(v) for v in p)}" rpy="{" ".join(fmt(v) for v in rpy)}"/>'


def model_to_urdf(model: RobotModel) -> str:
    """URDF text of ``model`` (parameters at their defaults); deterministic, no host paths."""
    baked = model.parameters
    model = model.numeric()
    links = _unique([b.name for b in model.bodies])
    joints = _unique([b.joint.name for b in model.bodies])
    lines = [
        '<?xml version="1.0"?>',
        _comment(
            f"Written by eomgen from {Path(model.source).name} ({model.name}, {model.dof} DOF). "
            "Body frames of eomgen's model; the tool link is the end-effector frame."
        ),
    ]
    g = [fmt(_f(v)) for v in model.gravity]
    lines.append(_comment(f"Gravity of the source: {', '.join(g)} (URDF has none; give it back to the reader: gravity {','.join(g)})"))
    if baked:
        values = ", ".join(f"{p.name}={fmt(_f(p.default))}" for p in baked)
        lines.append(_comment(f"Symbolic parameters baked in at their defaults: {values}"))
    lines += [f"<robot name={quoteattr(model.name)}>", f"  <link name={quoteattr(BASE_LINK)}/>"]
    for i, b in enumerate(model.bodies):
        R0, p0 = _arr(b.joint.origin.R), _arr(b.joint.origin.p).reshape(3)
        axis = _arr(b.joint.axis).reshape(3)
        axis = axis / np.linalg.norm(axis)
        off = _f(b.joint.offset)
        if b.joint.type == PRISMATIC:
            R, p = R0, p0 + R0 @ (axis * off)
        else:
            R, p = R0 @ _rodrigues(axis, off), p0
        m = _f(b.inertial.mass)
        c = _arr(b.inertial.com).reshape(3)
        I = _arr(b.inertial.inertia)
        parent = BASE_LINK if b.parent < 0 else links[b.parent]
        jtype = "prismatic" if b.joint.type == PRISMATIC else "continuous"
        lines += [
            f"  <link name={quoteattr(links[i])}>",
            "    <inertial>",
            f'      <origin xyz="{" ".join(fmt(v) for v in c)}" rpy="0 0 0"/>',
            f'      <mass value="{fmt(m)}"/>',
            f'      <inertia ixx="{fmt(I[0, 0])}" ixy="{fmt(I[0, 1])}" ixz="{fmt(I[0, 2])}" '
            f'iyy="{fmt(I[1, 1])}" iyz="{fmt(I[1, 2])}" izz="{fmt(I[2, 2])}"/>',
            "    </inertial>",
            "  </link>",
            f"  <joint name={quoteattr(joints[i])} type=\"{jtype}\">",
            f"    <parent link={quoteattr(parent)}/>",
            f"    <child link={quoteattr(links[i])}/>",
            _origin_xml(R, p, "    "),
            f'    <axis xyz="{" ".join(fmt(v) for v in axis)}"/>',
        ]
        if jtype == "prismatic":
            lines.append('    <!-- placeholder: URDF requires limits for prismatic joints, the source has none -->')
            lines.append('    <limit lower="-1000000" upper="1000000" effort="0" velocity="0"/>')
        lines.append("  </joint>")
    Rt, pt = _arr(model.tool.R), _arr(model.tool.p).reshape(3)
    lines += [
        f"  <link name={quoteattr(TOOL_LINK)}/>",
        '  <joint name="tool_joint" type="fixed">',
        f"    <parent link={quoteattr(links[-1])}/>",
        f"    <child link={quoteattr(TOOL_LINK)}/>",
        _origin_xml(Rt, pt, "    "),
        "  </joint>",
        "</robot>",
    ]
    return "\n".join(lines) + "\n"


def model_to_dh(model: RobotModel) -> str:
    """Modified-DH YAML text of a serial ``model`` whose joint frames are DH frames, else ConversionError."""
    model = model.numeric()
    rows = []
    for i, b in enumerate(model.bodies):
        where = f"joint '{b.joint.name}'"
        if b.parent != i - 1:
            raise ConversionError(f"{where}: a DH table describes a serial chain; this body's parent is not the previous one")
        axis = _arr(b.joint.axis).reshape(3)
        axis = axis / np.linalg.norm(axis)
        if abs(axis[0]) > FIT_TOL or abs(axis[1]) > FIT_TOL or axis[2] < 0:
            raise ConversionError(
                f"{where} does not fit a DH row: its axis ({', '.join(fmt(v) for v in axis)}) is not +z of its frame "
                "(DH moves every joint along its frame's z axis)"
            )
        R, p = _arr(b.joint.origin.R), _arr(b.joint.origin.p).reshape(3)
        if abs(R[0, 2]) > FIT_TOL:
            raise ConversionError(
                f"{where} does not fit a DH row: its z axis is not perpendicular to the previous frame's x axis "
                f"(R[0][2] = {R[0, 2]:.6g}; a DH row rotates only about x, then about z)"
            )
        alpha = math.atan2(-R[1, 2], R[2, 2])
        theta = math.atan2(-R[0, 1], R[0, 0]) + _f(b.joint.offset) * (b.joint.type != PRISMATIC)
        ca, sa = math.cos(alpha), math.sin(alpha)
        off_normal = p[1] * ca + p[2] * sa
        if abs(off_normal) > FIT_TOL:
            raise ConversionError(
                f"{where} does not fit a DH row: its origin is {off_normal:.6g} m off the plane spanned by the previous "
                "x axis and its own z axis (a DH row translates only along x, then along z)"
            )
        d = -p[1] * sa + p[2] * ca + _f(b.joint.offset) * (b.joint.type == PRISMATIC)
        c = _arr(b.inertial.com).reshape(3)
        I = _arr(b.inertial.inertia)
        rows.append(
            {
                "name": b.name,
                "joint": "prismatic" if b.joint.type == PRISMATIC else "revolute",
                "alpha": _clean(alpha),
                "a": _clean(p[0]),
                "theta": _clean(theta),
                "d": _clean(d),
                "mass": _clean(_f(b.inertial.mass)),
                "com": [_clean(v) for v in c],
                "inertia": {k: _clean(I[r, s]) for k, (r, s) in zip(("ixx", "iyy", "izz", "ixy", "ixz", "iyz"),
                                                                 ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))},
            }
        )
    Rt, pt = _arr(model.tool.R), _arr(model.tool.p).reshape(3)
    data = {
        "name": model.name,
        "convention": "modified",
        "gravity": [_clean(_f(g)) for g in model.gravity],
        "links": rows,
        "tool": {"xyz": [_clean(v) for v in pt], "rpy": [_clean(v) for v in rpy_from_matrix(Rt)]},
    }
    header = (
        f"# Written by eomgen from {Path(model.source).name}: modified (Craig) DH rows, one per joint;\n"
        "# inertial data in DH frame i (= the URDF joint's child link frame).\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)


def _clean(v) -> float | int:
    v = float(v)
    return 0 if v == 0 else v
