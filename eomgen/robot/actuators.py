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


def parse_drive(row: dict, expr, error, label: str, defaults: dict) -> JointDrive:
    """The :class:`JointDrive` of one link row; ``expr(value, field, link)`` parses, ``error(msg, link, field)``
    builds the RobotFileError."""
    values = {}
    for key, allowed, defaults_here in (("actuator", ACTUATOR_KEYS, {"gear_ratio": 1}), ("friction", FRICTION_KEYS, {})):
        raw = row.get(key)
        if raw is None:
            continue
        if not isinstance(raw, dict):
            raise error(f"expected a mapping with keys {', '.join(allowed)}, got {raw!r}", label, key)
        unknown = sorted(set(map(str, raw)) - set(allowed))
        if unknown:
            raise error(f"unknown key(s) {', '.join(unknown)}; expected some of {', '.join(allowed)}", label, key)
        for name in allowed:
            field = f"{key}.{name}"
            value = expr(raw.get(name, defaults_here.get(name, 0)), field, label)
            try:
                number = float(sp.sympify(value).xreplace(defaults))
            except (TypeError, ValueError):
                raise error("the value does not evaluate to a real number with the parameter defaults", label, field) from None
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
