"""URDF robot files: a safe XML read, chain selection and fixed-joint merging into the :class:`RobotModel`.

The file is read with the standard library's XML parser; a DOCTYPE (and with it any entity declaration)
is refused before the tree is built, so entity-expansion bombs and external entities never expand.
Meshes and ``package://`` references are never opened.

Mapping onto the general model: a URDF joint's ``<origin>`` is the transform from the parent link frame
to the joint frame, and the child link frame is the joint frame after the motion, which is exactly the
body frame of :class:`Joint`/:class:`Body`. ``continuous`` joints are revolute. Links attached by
``fixed`` joints are merged into the moving body they hang from (masses added, COM by the first moment,
inertias rotated with R I Rᵀ and moved by the parallel-axis theorem); the fixed transforms stay in the
next joint's origin and in the tool transform. ``mimic`` joints on the chain, ``floating`` and
``planar`` joints on the chain, and kinematic loops are rejected with the joint named.
"""

from __future__ import annotations

import hashlib
import math
import re
import warnings
import xml.etree.ElementTree as ET
import xml.parsers.expat
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from ..errors import EomgenWarning, RobotFileError
from .expressions import number
from .joints import Prismatic, Revolute
from .model import (
    DEFAULT_GRAVITY,
    INERTIA_KEYS,
    Body,
    Inertial,
    Joint,
    RobotModel,
    Transform,
    inertia_matrix,
    inertia_problem,
    rpy,
)

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
MOVING = {"revolute": Revolute.name, "continuous": Revolute.name, "prismatic": Prismatic.name}
"""URDF joint types eomgen models → the name of their joint kind."""


# ---------------------------------------------------------------------------------------- parsed file
@dataclass(frozen=True)
class UrdfInertial:
    mass: float
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    inertia: dict  # ixx, ixy, ixz, iyy, iyz, izz about the COM, in the inertial frame


@dataclass(frozen=True)
class UrdfLink:
    name: str
    inertial: UrdfInertial | None


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    mimic: str | None = None


@dataclass(frozen=True)
class UrdfRobot:
    """The tree of a URDF file, validated: links by name, joints in file order."""

    name: str
    links: dict
    joints: tuple
    path: str
    source_hash: str

    def parent_joint(self) -> dict:
        return {j.child: j for j in self.joints}

    def child_joints(self) -> dict:
        out = {name: [] for name in self.links}
        for j in self.joints:
            out[j.parent].append(j)
        return out

    def root(self) -> str:
        parents = self.parent_joint()
        return next(name for name in self.links if name not in parents)


class _Ctx:
    def __init__(self, path):
        self.path = path

    def error(self, message, element=None, field=None):
        return RobotFileError(self.path, message, link=element, field=field)


# ---------------------------------------------------------------------------------------- reading
def read_xml(path: Path, ctx: _Ctx | None = None) -> tuple[ET.Element, bytes]:
    """Parse the file; refuse DOCTYPE/ENTITY declarations before anything is expanded."""
    ctx = ctx or _Ctx(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ctx.error(f"cannot read the file ({exc.strerror})") from None

    class _Refused(Exception):
        pass

    def refuse(*_args):
        raise _Refused()

    guard = xml.parsers.expat.ParserCreate()
    guard.StartDoctypeDeclHandler = refuse
    guard.EntityDeclHandler = refuse
    try:
        guard.Parse(raw, True)
    except _Refused:
        raise ctx.error(
            "DOCTYPE/ENTITY declarations are not allowed in a URDF file (refused so that entity-expansion "
            "bombs and external entities are never expanded); remove the <!DOCTYPE ...> block"
        ) from None
    except xml.parsers.expat.ExpatError as exc:
        raise ctx.error(
            f"not well-formed XML at line {exc.lineno}, column {exc.offset + 1}: "
            f"{xml.parsers.expat.ErrorString(exc.code)}"
        ) from None
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:  # pragma: no cover - the guard pass already rejects bad XML
        raise ctx.error(f"not well-formed XML: {exc}") from None
    return root, raw


def _floats(ctx, text, count, element, field, default=None):
    if text is None:
        if default is None:
            raise ctx.error(f"missing; expected {count} number(s)", element, field)
        return default
    parts = text.split()
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        values = ()
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ctx.error(f"expected {count} finite number(s) separated by spaces, got {text!r}", element, field)
    return values


def _origin(ctx, parent_el, element):
    o = parent_el.find("origin")
    if o is None:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    xyz = _floats(ctx, o.get("xyz"), 3, element, "origin xyz", (0.0, 0.0, 0.0))
    rpy = _floats(ctx, o.get("rpy"), 3, element, "origin rpy", (0.0, 0.0, 0.0))
    return xyz, rpy


def _local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def parse_urdf(path) -> UrdfRobot:
    """Read and validate a URDF file: names, joint types, numbers, physical inertias, one tree."""
    path = Path(path)
    ctx = _Ctx(path)
    root, raw = read_xml(path, ctx)
    if _local(root.tag) != "robot":
        raise ctx.error(f"expected a <robot> root element, got <{_local(root.tag)}>")
    robot_name = root.get("name") or path.stem

    links: dict[str, UrdfLink] = {}
    for el in root:
        if _local(el.tag) != "link":
            continue
        name = el.get("name")
        if not name:
            raise ctx.error("a <link> without a name attribute", "link", "name")
        label = f"link '{name}'"
        if name in links:
            raise ctx.error("defined twice; link names must be unique", label)
        links[name] = UrdfLink(name, _inertial(ctx, el, label))

    joints: list[UrdfJoint] = []
    seen = set()
    for el in root:
        if _local(el.tag) != "joint":
            continue
        name = el.get("name")
        if not name:
            raise ctx.error("a <joint> without a name attribute", "joint", "name")
        label = f"joint '{name}'"
        if name in seen:
            raise ctx.error("defined twice; joint names must be unique", label)
        seen.add(name)
        jtype = el.get("type")
        if jtype not in JOINT_TYPES:
            raise ctx.error(f"unknown joint type {jtype!r}; expected one of {', '.join(JOINT_TYPES)}", label, "type")
        ends = {}
        for end in ("parent", "child"):
            e = el.find(end)
            if e is None or not e.get("link"):
                raise ctx.error(f'missing <{end} link="..."/>; every joint needs a parent and a child link', label, end)
            if e.get("link") not in links:
                raise ctx.error(f"{end} link {e.get('link')!r} is not defined by any <link>", label, end)
            ends[end] = e.get("link")
        xyz, rpy = _origin(ctx, el, label)
        axis = (1.0, 0.0, 0.0)
        if jtype in MOVING or jtype == "planar":
            a = el.find("axis")
            if a is not None:
                axis = _floats(ctx, a.get("xyz"), 3, label, "axis xyz", (1.0, 0.0, 0.0))
            norm = math.sqrt(sum(v * v for v in axis))
            if norm < 1e-12:
                raise ctx.error(f"the joint axis {' '.join(map(repr, axis))} has zero length", label, "axis xyz")
        mimic = el.find("mimic")
        joints.append(
            UrdfJoint(name, jtype, ends["parent"], ends["child"], xyz, rpy, axis, mimic.get("joint") if mimic is not None else None)
        )

    if not links:
        raise ctx.error("no <link> elements; expected at least one link", "robot")
    _check_tree(ctx, links, joints)
    return UrdfRobot(robot_name, links, tuple(joints), str(path), hashlib.sha256(raw).hexdigest())


def _inertial(ctx, link_el, label) -> UrdfInertial | None:
    el = link_el.find("inertial")
    if el is None:
        return None
    m = el.find("mass")
    if m is None or m.get("value") is None:
        raise ctx.error('missing <mass value="..."/> in <inertial>', label, "inertial/mass")
    (mass,) = _floats(ctx, m.get("value"), 1, label, "inertial/mass")
    if mass < 0:
        raise ctx.error(f"expected a non-negative mass, got {mass!r}", label, "inertial/mass")
    xyz, rpy = _origin(ctx, el, label)
    i = el.find("inertia")
    if i is None:
        raise ctx.error("missing <inertia ixx= ixy= ixz= iyy= iyz= izz=/> in <inertial>", label, "inertial/inertia")
    inertia = {}
    for k in INERTIA_KEYS:
        if i.get(k) is None:
            raise ctx.error(f"missing attribute {k}; expected all of {', '.join(INERTIA_KEYS)}", label, "inertial/inertia")
        (inertia[k],) = _floats(ctx, i.get(k), 1, label, f"inertial/inertia {k}")
    _check_inertia(ctx, inertia, label)
    return UrdfInertial(mass, xyz, rpy, inertia)


def _check_inertia(ctx, v, label):
    problem = inertia_problem(inertia_matrix(v).tolist())
    if problem:
        raise ctx.error(problem, label, "inertial/inertia")


def _check_tree(ctx, links, joints):
    parent_of = {}
    for j in joints:
        if j.parent == j.child:
            raise ctx.error(f"kinematic loop: link {j.child!r} is its own parent; URDF describes trees only", f"joint '{j.name}'")
        if j.child in parent_of:
            raise ctx.error(
                f"kinematic loop: link {j.child!r} is already the child of joint '{parent_of[j.child].name}'; "
                "a link has at most one parent joint (URDF describes trees, loops are not supported)",
                f"joint '{j.name}'",
            )
        parent_of[j.child] = j
    for start in links:  # follow parent joints upwards; a repeat is a cycle
        seen, link = [], start
        while link in parent_of:
            j = parent_of[link]
            if j.name in seen:
                cycle = seen[seen.index(j.name):]
                raise ctx.error(
                    f"kinematic loop: joints {', '.join(cycle)} form a cycle; URDF describes trees only",
                    f"joint '{cycle[0]}'",
                )
            seen.append(j.name)
            link = j.parent
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        raise ctx.error(f"expected one root link (a single tree), found {len(roots)}: {_names(roots)}", "robot")


def _names(items, limit=8) -> str:
    items = list(items)
    text = ", ".join(items[:limit])
    return text + (f", ... ({len(items)} in all)" if len(items) > limit else "")


# ---------------------------------------------------------------------------------------- numbers
def origin_transform(xyz, angles) -> Transform:
    """URDF ``<origin>`` (floats): translate by xyz (exact rationals), then roll-pitch-yaw (:func:`.model.rpy`)."""
    return rpy([number(v) for v in xyz], angles)


def _link_inertial(link: UrdfLink) -> Inertial:
    """The link's inertial data in its own link frame (massless when it has no ``<inertial>``)."""
    if link.inertial is None:
        return Inertial(sp.S.Zero, sp.ImmutableMatrix([0, 0, 0]), sp.ImmutableMatrix(sp.zeros(3)))
    u = link.inertial
    v = {k: number(x) for k, x in u.inertia.items()}
    local = Inertial(number(u.mass), sp.ImmutableMatrix([0, 0, 0]), inertia_matrix(v))
    return local.transformed(origin_transform(u.xyz, u.rpy))


def combine(parts) -> Inertial:
    """One rigid body from inertials in a common frame: masses add, COMs by first moments, inertias by
    the parallel-axis theorem about the combined COM."""
    parts = list(parts)
    mass = sum((sp.sympify(p.mass) for p in parts), sp.S.Zero)
    if mass == 0:
        inertia = sum((p.inertia for p in parts), sp.zeros(3))
        return Inertial(sp.S.Zero, sp.ImmutableMatrix([0, 0, 0]), sp.ImmutableMatrix(inertia))
    com = sum((p.mass * p.com for p in parts), sp.zeros(3, 1)) / mass
    inertia = sp.zeros(3)
    for p in parts:
        d = p.com - com
        inertia += p.inertia + p.mass * ((d.T * d)[0, 0] * sp.eye(3) - d * d.T)
    return Inertial(mass, sp.ImmutableMatrix(com), sp.ImmutableMatrix(inertia))


def parse_gravity(value, path):
    if value is None:
        return sp.ImmutableMatrix(DEFAULT_GRAVITY)
    if isinstance(value, str):
        value = value.split(",")
    try:
        g = [float(v) for v in value]
    except (TypeError, ValueError):
        g = []
    if len(g) != 3 or not all(math.isfinite(v) for v in g):
        raise RobotFileError(path, f"expected three comma-separated numbers such as 0,0,-9.81, got {value!r}", field="--gravity")
    return sp.ImmutableMatrix([number(v) for v in g])


def identifier(name: str) -> str:
    """A C/Python identifier for the generated code from a URDF robot name."""
    ident = re.sub(r"[^A-Za-z0-9_]", "_", name)
    if not ident or not ident[0].isalpha():
        ident = "robot_" + ident
    return ident


# ---------------------------------------------------------------------------------------- chain
@dataclass(frozen=True)
class Chain:
    base: str
    tip: str
    path: tuple  # joints base -> tip
    groups: tuple  # per anchor (base, then each moving body): {link: Transform anchor->link}
    ignored: tuple  # link names not part of the model


def select_chain(robot: UrdfRobot, base: str | None = None, tip: str | None = None) -> Chain:
    """The serial chain base → tip and the links rigidly attached to each of its bodies."""
    ctx = _Ctx(robot.path)
    parents, children = robot.parent_joint(), robot.child_joints()
    for option, name in (("--base", base), ("--tip", tip)):
        if name is not None and name not in robot.links:
            raise ctx.error(f"no link named {name!r}; links are {_names(robot.links, 20)}", field=option)
    base = base if base is not None else robot.root()

    def path_to(link):
        out = []
        while link != base:
            if link not in parents:
                return None
            j = parents[link]
            out.append(j)
            link = j.parent
        return out[::-1]

    subtree, stack = [], [base]
    while stack:
        link = stack.pop()
        subtree.append(link)
        stack.extend(j.child for j in reversed(children[link]))
    if tip is None:
        candidates = [
            link
            for link in subtree
            if not children[link] and any(j.type != "fixed" for j in path_to(link))
        ]
        if not candidates:
            raise ctx.error(f"no moving joint below the base link {base!r}; nothing to model", field="--base")
        if len(candidates) > 1:
            raise ctx.error(
                f"the tree below {base!r} has {len(candidates)} leaf links ({_names(candidates, 20)}); "
                "choose the end of the chain with --tip LINK",
                field="--tip",
            )
        tip = candidates[0]
    path = path_to(tip)
    if path is None:
        raise ctx.error(f"link {tip!r} is not below the base link {base!r}", field="--tip")
    moving = [j for j in path if j.type != "fixed"]
    if not moving:
        raise ctx.error(f"no moving joint between the base link {base!r} and the tip link {tip!r}", field="--tip")
    for j in path:
        label = f"joint '{j.name}'"
        if j.type in ("floating", "planar"):
            raise ctx.error(
                f"{j.type} joints are not supported: eomgen models fixed-base serial chains of revolute, continuous "
                "and prismatic joints (start the chain below it with --base LINK)",
                label,
                "type",
            )
        if j.mimic is not None and j.type != "fixed":
            raise ctx.error(
                f"mimic joints are not supported (this joint mimics {j.mimic!r}); make it fixed or remove the <mimic> "
                "element to treat it as an independent joint",
                label,
                "mimic",
            )

    anchors = [base] + [j.child for j in moving]
    groups = []
    for anchor in anchors:
        group, stack = {anchor: Transform.identity()}, [anchor]
        while stack:
            link = stack.pop()
            for j in children[link]:
                if j.type == "fixed":
                    group[j.child] = group[link] @ origin_transform(j.xyz, j.rpy)
                    stack.append(j.child)
        groups.append(group)
    used = set().union(*groups)
    ignored = tuple(name for name in robot.links if name not in used)
    return Chain(base, tip, tuple(path), tuple(groups), ignored)


# ---------------------------------------------------------------------------------------- model
def build_model(robot: UrdfRobot, chain: Chain, gravity=None) -> RobotModel:
    moving = [j for j in chain.path if j.type != "fixed"]
    bodies = []
    for k, j in enumerate(moving):
        parent_group = chain.groups[k]  # group 0 is the base
        origin = parent_group[j.parent] @ origin_transform(j.xyz, j.rpy)
        axis = sp.ImmutableMatrix([number(v) for v in j.axis])
        norm2 = (axis.T * axis)[0, 0]
        if norm2 != 1:
            if abs(float(norm2) - 1.0) > 1e-9:
                warnings.warn(
                    EomgenWarning(f"{robot.path}: joint '{j.name}': axis {' '.join(map(repr, j.axis))} is not a unit "
                                  "vector; normalised"),
                    stacklevel=2,
                )
            axis = sp.ImmutableMatrix(axis / sp.sqrt(norm2))
        group = chain.groups[k + 1]
        inertial = combine(_link_inertial(robot.links[link]).transformed(T) for link, T in group.items())
        joint = Joint(name=j.name, type=MOVING[j.type], origin=origin, axis=axis)
        bodies.append(Body(name=j.child, parent=k - 1, joint=joint, inertial=inertial))
    tool = chain.groups[-1][chain.tip]
    if chain.ignored:
        warnings.warn(
            EomgenWarning(
                f"{Path(robot.path).name}: ignoring {len(chain.ignored)} link(s) not on the chain "
                f"{chain.base} -> {chain.tip} (above the base or behind other moving joints): {_names(chain.ignored)}"
            ),
            stacklevel=2,
        )
    return RobotModel(
        name=identifier(robot.name),
        bodies=tuple(bodies),
        gravity=parse_gravity(gravity, robot.path),
        tool=tool,
        source=robot.path,
        source_hash=robot.source_hash,
        description=f"URDF robot {robot.name!r}, chain {chain.base} -> {chain.tip}",
    )


def load_urdf(path, base: str | None = None, tip: str | None = None, gravity=None) -> RobotModel:
    """Read a URDF file into a :class:`RobotModel` (chain ``base`` → ``tip``; gravity default [0, 0, -9.81])."""
    robot = parse_urdf(path)
    return build_model(robot, select_chain(robot, base, tip), gravity)
