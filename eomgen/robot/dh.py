"""DH-table robot files (YAML): validation and conversion into the general :class:`RobotModel`.

Standard (distal) DH rows are ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``; modified (Craig/Khalil) rows are
``Rx(alpha) Tx(a) Rz(theta) Tz(d)`` with the row's a/alpha being a_{i-1}/alpha_{i-1}. The joint variable
adds to theta (a joint rotating about z: revolute) or d (translating along z: prismatic), as the
``VARIABLE`` table says. Inertial data are given in DH frame i and moved into the body frame of the
general model.
"""

from __future__ import annotations

import hashlib
import keyword
import re
from pathlib import Path

import numpy as np
import sympy as sp
import yaml

from ..errors import ExpressionError, RobotFileError
from .actuators import parse_drive
from .expressions import parse_expression
from .joints import Prismatic, Revolute
from .model import (
    DEFAULT_GRAVITY,
    INERTIA_KEYS,
    Body,
    Inertial,
    Joint,
    Parameter,
    RobotModel,
    Transform,
    inertia_matrix,
    inertia_problem,
    rot_x,
    rot_z,
    rpy,
    translation,
)

TOP_KEYS = {"name", "convention", "gravity", "parameters", "links", "tool", "description"}
LINK_KEYS = {"name", "joint", "a", "alpha", "d", "theta", "mass", "com", "inertia", "actuator", "friction"}
VARIABLE = {Revolute.name: "theta", Prismatic.name: "d"}
"""The joint kinds a DH row can hold, by name, and the DH parameter their joint variable adds to."""
CONVENTIONS = ("standard", "modified")
IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
# Names the generated code or the derivation uses for its own symbols.
RESERVED = re.compile(r"^((q|qd|qdd|tau|t|x)\d+|pi|p|q|qd|qdd|tau|np|sqrt|sin|cos|DOF|PARAMETERS)$")


class _Context:
    """Where we are in the file, so every error names file, link and field."""

    def __init__(self, path):
        self.path = path

    def error(self, message, link=None, field=None):
        return RobotFileError(self.path, message, link=link, field=field)


def load_dh_yaml(path) -> RobotModel:
    """Read, validate and convert a DH YAML robot file."""
    path = Path(path)
    ctx = _Context(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ctx.error(f"cannot read the file ({exc.strerror})") from None
    try:
        data = yaml.safe_load(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ctx.error("the file is not UTF-8 text") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ctx.error(f"not valid YAML{where}: {problem}") from None
    return build_dh_model(data, ctx, hashlib.sha256(raw).hexdigest())


class _Fields:
    """Expressions and vectors of one file's fields, parsed with its parameter symbols; errors name the field."""

    def __init__(self, ctx: _Context, symbols):
        self.ctx, self.symbols = ctx, symbols

    def expr(self, value, field, link=None):
        try:
            return parse_expression(value, self.symbols)
        except ExpressionError as exc:
            raise self.ctx.error(str(exc), link=link, field=field) from None

    def vector(self, value, field, link=None, length=3):
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise self.ctx.error(f"expected a list of {length} numbers or expressions, got {value!r}", link=link, field=field)
        return [self.expr(v, f"{field}[{k}]", link) for k, v in enumerate(value)]


def build_dh_model(data, ctx: _Context, source_hash: str = "") -> RobotModel:
    name, convention = _header(data, ctx)
    params = _parameters(data.get("parameters"), ctx)
    fields = _Fields(ctx, {p.name: p.symbol for p in params})

    gravity = data.get("gravity")
    gravity = sp.ImmutableMatrix(DEFAULT_GRAVITY if gravity is None else fields.vector(gravity, "gravity"))

    links = data.get("links")
    if not isinstance(links, list) or not links:
        raise ctx.error("expected a non-empty list of link rows", field="links")

    defaults = {p.symbol: p.default for p in params}
    bodies = []
    post_prev = Transform.identity()
    for i, row in enumerate(links):
        body = _body(i, row, convention, post_prev, fields, defaults)
        bodies.append(body)
        post_prev = body.frame

    tool = _tool(data.get("tool"), fields)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ctx.error(f"expected a string, got {description!r}", field="description")
    return RobotModel(
        name=name,
        bodies=tuple(bodies),
        gravity=gravity,
        parameters=params,
        tool=post_prev @ tool,
        source=str(ctx.path),
        source_hash=source_hash,
        description=description,
    )


def _header(data, ctx: _Context):
    """(name, convention) of the file, after checking its top-level keys."""
    if not isinstance(data, dict):
        raise ctx.error("expected a mapping at the top level with keys name, convention, links, ...")
    unknown = sorted(set(map(str, data)) - TOP_KEYS)
    if unknown:
        raise ctx.error(f"unknown key(s) {', '.join(unknown)}; expected some of {', '.join(sorted(TOP_KEYS))}")
    name = data.get("name")
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        raise ctx.error(f"expected an identifier (letters, digits, _; starting with a letter), got {name!r}", field="name")
    convention = data.get("convention", "standard")
    if convention not in CONVENTIONS:
        raise ctx.error(f"expected one of {', '.join(CONVENTIONS)}, got {convention!r}", field="convention")
    return name, convention


def _body(i, row, convention, post_prev: Transform, fields: _Fields, defaults) -> Body:
    """Body i from its DH row; ``post_prev`` is the previous row's fixed part after its joint motion."""
    ctx = fields.ctx
    label = f"link {i + 1}"
    if isinstance(row, dict) and isinstance(row.get("name"), str):
        label += f" ({row['name']})"
    if not isinstance(row, dict):
        raise ctx.error(f"expected a mapping with joint, a, alpha, d, theta, mass, com, inertia; got {row!r}", link=label)
    unknown = sorted(set(map(str, row)) - LINK_KEYS)
    if unknown:
        raise ctx.error(f"unknown key(s) {', '.join(unknown)}; expected some of {', '.join(sorted(LINK_KEYS))}", link=label)
    link_name = row.get("name", f"link{i + 1}")
    if not isinstance(link_name, str) or not link_name:
        raise ctx.error(f"expected a non-empty string, got {link_name!r}", link=label, field="name")
    jtype = row.get("joint", Revolute.name)
    if jtype not in VARIABLE:
        raise ctx.error(f"unknown joint type {jtype!r}; expected {' or '.join(VARIABLE)}", link=label, field="joint")
    dh = {k: fields.expr(row.get(k, 0), k, label) for k in ("a", "alpha", "d", "theta")}
    if "mass" not in row:
        raise ctx.error("missing; expected the link's mass in kg (a number or expression)", link=label, field="mass")
    mass = fields.expr(row["mass"], "mass", label)
    com = sp.ImmutableMatrix(fields.vector(row.get("com", [0, 0, 0]), "com", label))
    inertia = _inertia(row.get("inertia", {}), fields.expr, ctx, label)
    _check_physical(mass, inertia, defaults, ctx, label)

    origin, offset, post = _placement(convention, VARIABLE[jtype], post_prev, **dh)
    drive = parse_drive(row, fields.expr, lambda msg, link, field: ctx.error(msg, link=link, field=field), label, defaults)
    joint = Joint(name=f"joint{i + 1}", type=jtype, origin=origin, axis=sp.ImmutableMatrix([0, 0, 1]), offset=offset, drive=drive)
    inertial = Inertial(mass, com, inertia).transformed(post)
    return Body(name=link_name, parent=i - 1, joint=joint, inertial=inertial, frame=post)


def _placement(convention, variable, post_prev: Transform, a, alpha, d, theta):
    """(joint origin, offset, post) of one DH row: the joint variable plus its constant offset (``variable``:
    theta or d) is the motion about/along z; the rest of the row is fixed, before it (origin, after the
    previous row's ``post_prev``) or after it (``post``, the body frame → DH frame i)."""
    if convention == "standard":
        if variable == "theta":
            return post_prev, theta, translation(0, 0, d) @ translation(a, 0, 0) @ rot_x(alpha)
        return post_prev @ rot_z(theta), d, translation(a, 0, 0) @ rot_x(alpha)
    if variable == "theta":  # Tz(d) commutes with Rz(theta + q)
        return rot_x(alpha) @ translation(a, 0, 0) @ translation(0, 0, d), theta, Transform.identity()
    return rot_x(alpha) @ translation(a, 0, 0) @ rot_z(theta), d, Transform.identity()


def _tool(t, fields: _Fields) -> Transform:
    """The tool transform (last DH frame → end effector) from the file's ``tool`` mapping."""
    if t is None:
        return Transform.identity()
    if not isinstance(t, dict) or set(map(str, t)) - {"xyz", "rpy"}:
        raise fields.ctx.error(f"expected a mapping with keys xyz and rpy, got {t!r}", field="tool")
    return rpy(fields.vector(t.get("xyz", [0, 0, 0]), "tool.xyz"), fields.vector(t.get("rpy", [0, 0, 0]), "tool.rpy"))


def _parameters(raw, ctx) -> tuple[Parameter, ...]:
    if raw is None:
        return ()
    if not isinstance(raw, dict):
        raise ctx.error(f"expected a mapping of parameter name -> default value, got {raw!r}", field="parameters")
    out = []
    for key, value in raw.items():
        field = f"parameters.{key}"
        if not isinstance(key, str) or not IDENTIFIER.match(key) or keyword.iskeyword(key):
            raise ctx.error("expected an identifier (letters, digits, _; starting with a letter)", field=field)
        if RESERVED.match(key):
            raise ctx.error("this name is reserved for eomgen's own symbols (q1, qd1, t1, p, pi, ...); rename it", field=field)
        try:
            default = parse_expression(value, {})
        except ExpressionError as exc:
            raise ctx.error(f"expected a numeric default value: {exc}", field=field) from None
        out.append(Parameter(key, sp.Symbol(key, real=True), default))
    return tuple(out)


def _inertia(raw, expr, ctx, label) -> sp.ImmutableMatrix:
    if isinstance(raw, dict):
        unknown = sorted(set(map(str, raw)) - set(INERTIA_KEYS))
        if unknown:
            raise ctx.error(f"unknown key(s) {', '.join(unknown)}; expected some of {', '.join(INERTIA_KEYS)}", link=label, field="inertia")
        return inertia_matrix({k: expr(raw.get(k, 0), f"inertia.{k}", label) for k in INERTIA_KEYS})
    if isinstance(raw, list) and len(raw) == 3 and all(isinstance(r, list) and len(r) == 3 for r in raw):
        m = sp.ImmutableMatrix([[expr(raw[r][c], f"inertia[{r}][{c}]", label) for c in range(3)] for r in range(3)])
        for r, c in ((0, 1), (0, 2), (1, 2)):
            if sp.simplify(m[r, c] - m[c, r]) != 0:
                raise ctx.error(
                    f"the inertia matrix is not symmetric: entry [{r}][{c}] = {m[r, c]} but [{c}][{r}] = {m[c, r]}",
                    link=label,
                    field="inertia",
                )
        return m
    raise ctx.error(
        f"expected a mapping with keys {', '.join(INERTIA_KEYS)} (omitted keys are 0) or a symmetric 3x3 list, got {raw!r}",
        link=label,
        field="inertia",
    )


def _check_physical(mass, inertia, defaults, ctx, label):
    """Mass >= 0, inertia positive semi-definite and obeying the triangle inequality (at the defaults)."""
    try:
        m = float(sp.sympify(mass).xreplace(defaults))
        I = np.array(inertia.xreplace(defaults).evalf(), dtype=float)
    except (TypeError, ValueError):
        raise ctx.error("the value does not evaluate to a real number with the parameter defaults", link=label, field="mass/inertia") from None
    if not np.isfinite(m) or m < 0:
        raise ctx.error(f"expected a non-negative mass, got {m}", link=label, field="mass")
    problem = inertia_problem(I)
    if problem:
        raise ctx.error(problem, link=label, field="inertia")
