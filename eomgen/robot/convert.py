"""Conversion between robot descriptions: any model → URDF, and URDF → modified-DH YAML where it fits.

Model → URDF: one link per body (inertial at the COM, inertia about the COM in the body frame), one joint
per body whose ``<origin>`` is the joint's fixed transform with the constant offset folded in (URDF has no
offset), a base link and a ``tool`` link fixed to the last body at the end-effector frame. Revolute joints
are written ``continuous`` (a DH table has no limits); prismatic joints need a ``<limit>`` in URDF and get a
placeholder. Symbolic parameters are baked in at their defaults (URDF holds numbers only), with a warning.

Model (e.g. URDF) → DH: modified (Craig) DH frames are placed on the joint axes at q = 0 (x_i along the common
normal from axis i to axis i+1, origin at its foot; for parallel axes where x_{i-1} meets axis i), which is
possible for every serial chain; inertial data and the tool are re-expressed in those frames. A DH table has
no base transform, so the first joint axis must be perpendicular to the base x axis and meet it; when it
does not, the error names that joint.

The written URDF is well-formed XML whatever the names hold: names are attribute values escaped like
:func:`xml.sax.saxutils.quoteattr` (quotes, ``<``, ``&``, tabs and newlines as character references),
characters XML 1.0 cannot hold at all (other control characters, lone surrogates, U+FFFE/U+FFFF) become
``_`` (names stay unique), and text in comments is one line of printable text without ``--``.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import sympy as sp
import yaml

from ..errors import ConversionError, EomgenWarning
from .dh import VARIABLE as DH_KINDS
from .joints import Prismatic, Revolute
from .model import INERTIA_ENTRIES, INERTIAL_FORMS, Inertial, RobotModel, Transform, rpy_from_matrix
from .urdf import _names

URDF_TYPE = {Revolute.name: "continuous", Prismatic.name: "prismatic"}
"""Joint kind name → the URDF joint type written for it (revolute as continuous: a model has no limits)."""

BASE_LINK = "base_link"
TOOL_LINK = "tool"
TOOL_JOINT = "tool_joint"
FIT_TOL = 1e-9  # absolute tolerance (m, and unitless for rotation entries) for the first joint to fit a DH row


def _f(x) -> float:
    return float(sp.N(sp.sympify(x), 30))


def _arr(m) -> np.ndarray:
    return np.array([[_f(e) for e in row] for row in sp.Matrix(m).tolist()], dtype=float)


def fmt(v: float) -> str:
    """Shortest text that reads back as exactly the same double ("0" for zero)."""
    v = float(v)
    return "0" if v == 0 else repr(v)


def _body_placement(b):
    """(R, p, unit axis) of body b in its parent at q = 0: the joint origin with the constant offset folded in
    (by the joint's NumPy twin)."""
    R0, p0 = _arr(b.joint.origin.R), _arr(b.joint.origin.p).reshape(3)
    axis = _arr(b.joint.axis).reshape(3)
    axis = axis / np.linalg.norm(axis)
    R, p = b.joint.kind(axis, _f(b.joint.offset)).placed_numeric(R0, p0, 0.0)
    return R, p, axis


_NOT_XML = re.compile("[^\t\n\r\x20-\x7e\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
"""Characters XML 1.0 cannot hold (plus DEL and the C1 controls, which it only discourages)."""


def xml_name(name) -> str:
    """``name`` as XML 1.0 can hold it: every character it cannot hold becomes ``_`` (empty → ``_``)."""
    return _NOT_XML.sub("_", str(name)) or "_"


def one_line(text) -> str:
    """``text`` as one line of printable characters: control, unprintable and non-XML characters escaped."""
    return "".join(
        c if c.isprintable() and not _NOT_XML.match(c) else c.encode("unicode_escape", "backslashreplace").decode("ascii")
        for c in str(text)
    )


def _unique(names, reserved=(BASE_LINK, TOOL_LINK)):
    out, seen = [], set(reserved)
    for n in names:
        n = xml_name(n)
        cand, k = n, 2
        while cand in seen:
            cand, k = f"{n}_{k}", k + 1
        seen.add(cand)
        out.append(cand)
    return out


def _comment(text: str) -> str:
    """An XML comment: one line of printable text without '--' (which a comment may not contain) and not
    ending in '-'."""
    text = one_line(text)
    while "--" in text:
        text = text.replace("--", "- -")
    return f"<!-- {text.rstrip('-')} -->"


def _origin_xml(R, p, indent):
    rpy = rpy_from_matrix(R)
    return f'{indent}<origin xyz="{" ".join(fmt(v) for v in p)}" rpy="{" ".join(fmt(v) for v in rpy)}"/>'


def _bake(model: RobotModel, why: str) -> RobotModel:
    """``model`` with its parameters at their defaults, saying so (an :class:`EomgenWarning`) when it has any."""
    if model.parameters:
        names = _names(p.name for p in model.parameters)
        warnings.warn(EomgenWarning(f"{model.name}: {why}: the symbolic parameters {names} are baked in at their "
                                    "defaults"), stacklevel=3)
    return model.numeric()


def _check_form(inertial):
    if inertial is not None and inertial not in INERTIAL_FORMS:
        raise ConversionError(f"inertial form {one_line(inertial)!r}: this format holds {' or '.join(INERTIAL_FORMS)}")


def model_to_urdf(model: RobotModel, inertial: str | None = None) -> str:
    """URDF text of ``model`` (parameters at their defaults); deterministic, no host paths. URDF holds the COM
    form only (``inertial`` None or ``"com"``): linear-form data are converted at the defaults, and a
    massless link is written with mass 0 at its frame origin, its inertia about the origin."""
    if inertial == "linear":
        raise ConversionError(
            "URDF holds only mass, COM and inertia about the COM; the linear form (first_moment, inertia_origin) "
            "can be written with --to dh"
        )
    _check_form(inertial)
    baked = model.parameters
    linear = [b for b in model.bodies if b.inertial.form == "linear"]
    model = _bake(model, "URDF holds numbers only (the values are listed in a comment)")
    links = _unique([b.name for b in model.bodies])
    joints = _unique([b.joint.name for b in model.bodies], (TOOL_JOINT,))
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
    if linear:
        lines.append(_comment(
            f"{len(linear)} link(s) given in the linear form (first moment, inertia about the frame origin): written as "
            "mass, COM and inertia about the COM, which is all URDF holds"
        ))
    massless = [links[i] for i, b in enumerate(model.bodies) if b.inertial.mass == 0]
    if massless:
        lines.append(_comment(
            f"Massless link(s) {', '.join(massless)}: mass 0 at the link frame origin, inertia about that origin"
        ))
    lines += [f"<robot name={quoteattr(xml_name(model.name))}>", f"  <link name={quoteattr(BASE_LINK)}/>"]
    for i, b in enumerate(model.bodies):
        if b.joint.type not in URDF_TYPE:
            raise ConversionError(f"joint '{one_line(b.joint.name)}': URDF has no joint type for a {b.joint.type} joint")
        R, p, axis = _body_placement(b)
        m = _f(b.inertial.mass)
        c = _arr(b.inertial.com).reshape(3)  # the origin for a massless link (h = 0 at the defaults)
        I = _arr(b.inertial.inertia)
        parent = BASE_LINK if b.parent < 0 else links[b.parent]
        jtype = URDF_TYPE[b.joint.type]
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
        if jtype != "continuous":
            lines.append(f'    <!-- placeholder: URDF requires limits for {jtype} joints, the source has none -->')
            lines.append('    <limit lower="-1000000" upper="1000000" effort="0" velocity="0"/>')
        lines.append("  </joint>")
    Rt, pt = _arr(model.tool.R), _arr(model.tool.p).reshape(3)
    lines += [
        f"  <link name={quoteattr(TOOL_LINK)}/>",
        f"  <joint name={quoteattr(TOOL_JOINT)} type=\"fixed\">",
        f"    <parent link={quoteattr(links[-1])}/>",
        f"    <child link={quoteattr(TOOL_LINK)}/>",
        _origin_xml(Rt, pt, "    "),
        "  </joint>",
        "</robot>",
    ]
    return "\n".join(lines) + "\n"


def _pose(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _zero_pose_frames(model: RobotModel):
    """World pose (4x4) of every body frame at q = 0 (offsets included) and each joint axis (body frame)."""
    poses, axes = [], []
    for b in model.bodies:
        R, p, axis = _body_placement(b)
        local = _pose(R, p)
        poses.append((poses[b.parent] if b.parent >= 0 else np.eye(4)) @ local)
        axes.append(axis)
    return poses, axes


def _perpendicular(v, z):
    """The unit part of v perpendicular to z, or None when v is (nearly) along z."""
    w = v - (v @ z) * z
    n = np.linalg.norm(w)
    return w / n if n > 1e-12 else None


def dh_frames(model: RobotModel):
    """World poses (q = 0) of modified-DH frames 1..n: frame i on joint axis i, x_i along the common normal
    to axis i+1 (origin at its foot); for parallel axes the origin is where x_{i-1} meets axis i."""
    poses, axes = _zero_pose_frames(model)
    lines = [(W[:3, 3], W[:3, :3] @ a) for W, a in zip(poses, axes)]
    frames, prev = [], np.eye(4)
    for i, (o, z) in enumerate(lines):
        x = None
        origin = o + ((prev[:3, 3] - o) @ z) * z  # on axis i, closest to the previous DH origin
        if i + 1 < len(lines):
            o2, z2 = lines[i + 1]
            c = np.cross(z, z2)
            if np.linalg.norm(c) > 1e-12:  # skew or intersecting: the unique common normal
                # closest points o + t z and o2 + s z2
                A = np.array([[z @ z, -(z @ z2)], [z @ z2, -(z2 @ z2)]])
                t, s_ = np.linalg.solve(A, np.array([(o2 - o) @ z, (o2 - o) @ z2]))
                origin = o + t * z
                x = _perpendicular(o2 + s_ * z2 - origin, z)
                if x is None:  # intersecting axes
                    x = c / np.linalg.norm(c)
            else:  # parallel: normal from the chosen origin to axis i+1
                x = _perpendicular(o2 - origin, z)
        if x is None:  # last joint, or coincident axes: keep the previous x (θ = 0) if possible
            x = _perpendicular(prev[:3, 0], z)
        if x is None:
            x = _perpendicular(poses[i][:3, 0], z)
        if x is None:
            x = _perpendicular(poses[i][:3, 1], z)
        frames.append(_pose(np.column_stack([x, np.cross(z, x), z]), origin))
        prev = frames[-1]
    return poses, frames


def _inertial_fields(ine: Inertial, form: str) -> dict:
    """A DH row's inertial keys of numeric ``ine`` in ``form`` (:data:`.model.INERTIAL_FORMS`)."""
    vec, mat = (ine.com, ine.inertia) if form == "com" else (ine.first_moment, ine.inertia_origin)
    I = _arr(mat)
    keys = ("com", "inertia") if form == "com" else ("first_moment", "inertia_origin")
    return {
        keys[0]: [_clean(v) for v in _arr(vec).reshape(3)],
        keys[1]: {k: _clean(I[r, s]) for k, (r, s) in INERTIA_ENTRIES.items()},
    }


def model_to_dh(model: RobotModel, inertial: str | None = None) -> str:
    """Modified-DH YAML text of a serial ``model``, or :class:`ConversionError` naming the joint that does
    not fit. Frames are re-chosen along each joint axis (DH frames), inertial data and the tool re-expressed
    (numerically: parameters at their defaults, with a warning).
    ``inertial``: write every link's inertial data in that form (``com`` or ``linear``); None keeps each
    link's form of the source."""
    _check_form(inertial)
    model = _bake(model, "the DH frames are computed numerically")
    for i, b in enumerate(model.bodies):
        if b.parent != i - 1:
            raise ConversionError(
                f"joint '{one_line(b.joint.name)}': a DH table describes a serial chain; this body's parent is not the previous one"
            )
        if b.joint.type not in DH_KINDS:
            raise ConversionError(f"joint '{one_line(b.joint.name)}': a DH row holds {' or '.join(DH_KINDS)} joints, not {b.joint.type}")
    poses, frames = dh_frames(model)
    rows, prev = [], np.eye(4)
    for i, b in enumerate(model.bodies):
        where = f"joint '{one_line(b.joint.name)}'"
        T = np.linalg.solve(prev, frames[i])
        R, p = T[:3, :3], T[:3, 3]
        if abs(R[0, 2]) > FIT_TOL:
            raise ConversionError(
                f"{where} does not fit a DH row: its axis is not perpendicular to the base x axis (R[0][2] = "
                f"{R[0, 2]:.6g}); a DH table has no base transform, so the first joint axis must be perpendicular "
                "to the base x axis and meet it"
            )
        alpha = math.atan2(-R[1, 2], R[2, 2])
        ca, sa = math.cos(alpha), math.sin(alpha)
        off_normal = p[1] * ca + p[2] * sa
        if abs(off_normal) > FIT_TOL:
            raise ConversionError(
                f"{where} does not fit a DH row: its axis passes {off_normal:.6g} m away from the base x axis; a DH "
                "table has no base transform, so the first joint axis must be perpendicular to the base x axis and meet it"
            )
        theta = math.atan2(-R[0, 1], R[0, 0])
        d = -p[1] * sa + p[2] * ca
        F_inv = np.linalg.solve(frames[i], poses[i])  # body frame -> DH frame
        Rf, pf = F_inv[:3, :3], F_inv[:3, 3]
        ine = b.inertial.transformed(Transform(sp.ImmutableMatrix(Rf), sp.ImmutableMatrix(pf)))
        rows.append(
            {
                "name": b.name,
                "joint": b.joint.type,
                "alpha": _clean(alpha),
                "a": _clean(p[0]),
                "theta": _clean(theta),
                "d": _clean(d),
                "mass": _clean(_f(b.inertial.mass)),
                **_inertial_fields(ine, inertial or b.inertial.form),
            }
        )
        prev = frames[i]
    tool = np.linalg.solve(frames[-1], poses[-1]) @ _arr(model.tool.matrix())
    data = {
        "name": model.name,
        "convention": "modified",
        "gravity": [_clean(_f(g)) for g in model.gravity],
        "links": rows,
        "tool": {"xyz": [_clean(v) for v in tool[:3, 3]], "rpy": [_clean(v) for v in rpy_from_matrix(tool[:3, :3])]},
    }
    header = (
        f"# Written by eomgen from {one_line(Path(model.source).name)}: modified (Craig) DH rows, one per joint.\n"
        "# DH frame i lies on joint axis i (x_i along the common normal to axis i+1); inertial data are\n"
        "# expressed in DH frame i, the tool is the end-effector frame in DH frame n.\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)


ROUND_OFF = 1e-13
"""Relative size of the floating-point noise the frame arithmetic leaves in a converted number (a few hundred
ulp): a value is written as the shortest decimal within it (0.39225000000000004 -> 0.39225), a value within
it of a multiple of pi/12 as that multiple's double (3.141592653589793)."""


def _clean(v) -> float | int:
    """``v`` for the written file: rounding residue (|v| < 1e-15, e.g. cos(pi/2)) an exact 0, a multiple of
    pi/12 (an angle) that multiple, otherwise the double of the shortest decimal within :data:`ROUND_OFF`
    (relative) of ``v``; its ``repr`` is then the shortest text that reads back as it."""
    v = float(v)
    if abs(v) < 1e-15:
        return 0
    k = round(v / (math.pi / 12))
    if k and abs(k * math.pi / 12 - v) <= ROUND_OFF * abs(v):
        return k * math.pi / 12 if k % 12 else k // 12 * math.pi
    for digits in range(1, 18):
        short = float(f"{v:.{digits}g}")
        if abs(short - v) <= ROUND_OFF * abs(v):
            return short
    return v


WRITERS = {"urdf": model_to_urdf, "dh": model_to_dh}
"""``eomgen convert --to``: the description writers by format name."""
FORMATS = tuple(WRITERS)
