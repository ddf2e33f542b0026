"""One lever at a time: op counts and generation time of each optimisation switched off and on.

Levers: the Coriolis algorithm (per-body Jacobian formula vs the body-coordinate recursion), gravity
(RNEA with zero velocities vs composite first moments), skipping the joint rotation of axisymmetric
composite inertias, the final CSE pass of lowering (none / sympy.cse /
SymEngine's cse), regrouping the inertial parameters onto the parents, factoring shared coefficients out of
sums, product sharing in the incremental CSE, and every algorithm variant that lowering
chooses from by op count (forward dynamics: LDLᵀ vs articulated-body; inverse dynamics: RNEA with cross
products vs Khalil's U matrix). The sympy cache is cleared before every configuration so that no
configuration profits from another's work.
"""

from __future__ import annotations

import time

from sympy.core.cache import clear_cache

from ..pipeline import Derivation
from ..quantities import DEFAULT_QUANTITIES as QUANTITIES
from ..symbolic.options import VARIANTS, DeriveOptions

DEFAULT = DeriveOptions()


def _measure(model, names, options: DeriveOptions = DEFAULT, variant=None):
    """Derive and lower ``names`` afresh (sympy cache cleared) with ``options``; times, op counts, meta."""
    clear_cache()
    t0 = time.perf_counter()
    d = Derivation(model, options=options)
    for n in names:
        d.program(n, variant)
    t1 = time.perf_counter()
    routines = [d.routine(n, variant) for n in names]
    t2 = time.perf_counter()
    ops = {r.name: {"mul": r.op_count().mul, "add": r.op_count().add, "total": r.op_count().total} for r in routines}
    meta = {} if variant else {r.name: {k: str(v) for k, v in r.meta.items()} for r in routines if r.meta}
    return {"derive_s": t1 - t0, "lower_s": t2 - t1, "ops": ops, "meta": meta,
            "mul": sum(v["mul"] for v in ops.values()), "add": sum(v["add"] for v in ops.values())}


# (label, quantities measured, options): one lever changed at a time; the default configuration follows each.
LEVERS = (
    ("coriolis: per-body Jacobian formula", ("coriolis_matrix",), DeriveOptions(coriolis="jacobian")),
    ("coriolis: body-coordinate recursion (default)", ("coriolis_matrix",), DEFAULT),
    ("gravity: RNEA(q, 0, 0)", ("gravity",), DeriveOptions(gravity="rnea")),
    ("gravity: composite first moments (default)", ("gravity",), DEFAULT),
    ("M, C: always rotate composite inertias", ("mass_matrix", "coriolis_matrix"), DeriveOptions(axisymmetric=False)),
    ("M, C: skip the rotation of inertias symmetric about the joint axis (default)", ("mass_matrix", "coriolis_matrix"),
     DEFAULT),
    ("final CSE: none", None, DeriveOptions(cse="none")),
    ("final CSE: sympy.cse", None, DeriveOptions(cse="sympy")),
    ("final CSE: SymEngine cse (default)", None, DEFAULT),
    ("inertial parameters: as given", None, DeriveOptions(regroup=False)),
    ("inertial parameters: regrouped onto the parents (default)", None, DEFAULT),
    ("coefficient factoring: off", None, DeriveOptions(factor=False)),
    ("coefficient factoring: c·a + c·b → c·(a + b) (default)", None, DEFAULT),
    ("incremental CSE: + shared products", None, DeriveOptions(share_products=True)),
    ("incremental CSE: whole right-hand sides (default)", None, DEFAULT),
)


def levers(model, names=None) -> dict:
    """``{label: measurement}`` of every lever of ``LEVERS`` and every algorithm variant, for ``model``."""
    names = list(names or QUANTITIES)
    out = {}
    for label, measured, options in LEVERS:
        out[label] = _measure(model, list(measured) if measured else names, options)
    for name in names:
        for variant in VARIANTS.get(name, ()):
            out[f"{name}: {variant}"] = _measure(model, [name], DEFAULT, variant)
    return out
