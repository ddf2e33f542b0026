"""Robot-file fields for joint actuators and friction, turned into :class:`JointDrive` data.

Per link, both optional (omitted: a bare rigid-body joint)::

    actuator: {rotor_inertia: J_m, gear_ratio: G}        # reflected inertia G² J_m on M's diagonal
    friction: {viscous: F_v, coulomb: F_c, smoothing: ε}  # τ_f = F_v q̇ + F_c sign(q̇)  (ε > 0: tanh(q̇/ε))

G is motor rotation per unit joint motion (rad/rad; for a lead screw of pitch c m/rad, G = 1/c, Kurdila &
Ben-Tzvi, *Dynamics and Control of Robotic Systems*, Ex. 6.13). Every value may be a number or an expression of the file's parameters; at the parameter
defaults J_m, F_v, F_c and ε must be >= 0.
"""

from __future__ import annotations

import sympy as sp

from .model import JointDrive

ACTUATOR_KEYS = ("rotor_inertia", "gear_ratio")
FRICTION_KEYS = ("viscous", "coulomb", "smoothing")


KINDS = {"rotor_inertia": "rotor_inertia", "gear_ratio": "gear_ratio", "viscous": "friction", "coulomb": "friction",
         "smoothing": "smoothing"}
"""The range (``dh.RANGES`` kind) each value must lie in at the parameter defaults."""


def parse_drive(row: dict, expr, error, label: str, defaults: dict, check=None) -> JointDrive:
    """The :class:`JointDrive` of one link row; ``expr(value, field, link)`` parses, ``error(msg, link, field)``
    builds the RobotFileError, ``check(expr, field, link, kind)`` checks the value at the defaults is finite,
    real and in range (without it: a finite real value, >= 0 but for the gear ratio)."""
    from .expressions import numeric_value
    from ..errors import ExpressionError

    values = {}
    for key, allowed, defaults_here in (("actuator", ACTUATOR_KEYS, {"gear_ratio": 1}), ("friction", FRICTION_KEYS, {})):
        raw = row.get(key)
        if raw is None:
            continue
        if not isinstance(raw, dict):
            raise error(f"expected a mapping with keys {', '.join(allowed)}, got {_shown(raw)}", label, key)
        unknown = ", ".join(sorted(_shown(k) for k in raw if not (isinstance(k, str) and k in allowed)))
        if unknown:
            raise error(f"unknown key(s) {unknown}; expected some of {', '.join(allowed)}", label, key)
        for name in allowed:
            field = f"{key}.{name}"
            value = expr(raw.get(name, defaults_here.get(name, 0)), field, label)
            if check is not None:
                check(value, field, label, KINDS[name])
            else:
                try:
                    number = numeric_value(value, defaults)
                except ExpressionError as exc:
                    raise error(f"the value does not evaluate to a real number with the parameter defaults: {exc}", label, field) from None
                if name != "gear_ratio" and not number >= 0:
                    raise error(f"expected a value >= 0, got {number}", label, field)
            values[name] = value
    if not values:
        return JointDrive()
    armature = values.get("rotor_inertia", sp.S.Zero) * values.get("gear_ratio", sp.S.One) ** 2
    return JointDrive(
        armature=sp.sympify(armature),
        viscous=values.get("viscous", sp.S.Zero),
        coulomb=values.get("coulomb", sp.S.Zero),
        smoothing=values.get("smoothing", sp.S.Zero),
    )


def _shown(value, limit: int = 60) -> str:
    if isinstance(value, str) and value.isprintable() and len(value) <= limit:
        return value
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
