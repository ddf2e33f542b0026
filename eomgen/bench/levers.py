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

import functools
import importlib
import time
from contextlib import contextmanager

from sympy.core.cache import clear_cache

from ..ir import lower_all
from ..symbolic import QUANTITIES, derive
from ..symbolic import program as program_mod

_derive_mod = importlib.import_module("eomgen.symbolic.derive")
_lower_mod = importlib.import_module("eomgen.ir.lower")


@contextmanager
def _patched(obj, name, value):
    old = getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, old)


def _measure(model, names, cse=True, factor=True):
    clear_cache()
    t0 = time.perf_counter()
    d = derive(model)
    for n in names:
        d.program(n)
    t1 = time.perf_counter()
    routines = lower_all(d, names, cse=cse, factor=factor)
    t2 = time.perf_counter()
    ops = {r.name: {"mul": r.op_count().mul, "add": r.op_count().add, "total": r.op_count().total} for r in routines}
    meta = {r.name: {k: str(v) for k, v in r.meta.items()} for r in routines if r.meta}
    return {"derive_s": t1 - t0, "lower_s": t2 - t1, "ops": ops, "meta": meta,
            "mul": sum(v["mul"] for v in ops.values()), "add": sum(v["add"] for v in ops.values())}


def _measure_variant(model, name, variant):
    from ..ir import lower

    clear_cache()
    t0 = time.perf_counter()
    d = derive(model)
    d.program(name, variant)
    t1 = time.perf_counter()
    r = lower(d, name, variant=variant)
    t2 = time.perf_counter()
    c = r.op_count()
    return {"derive_s": t1 - t0, "lower_s": t2 - t1, "ops": {name: {"mul": c.mul, "add": c.add, "total": c.total}},
            "meta": {}, "mul": c.mul, "add": c.add}


def levers(model, names=None) -> dict:
    names = list(names or QUANTITIES)
    out = {}
    from ..symbolic import coriolis as cor

    jac = functools.partial(cor.coriolis_matrix, algorithm="jacobian")
    with _patched(_derive_mod, "coriolis_matrix", jac):
        out["coriolis: per-body Jacobian formula"] = _measure(model, ["coriolis_matrix"])
    out["coriolis: body-coordinate recursion (default)"] = _measure(model, ["coriolis_matrix"])

    from ..symbolic.newton_euler import rnea

    def rnea_gravity(P, model, kin, inertials):
        zeros = [0] * model.dof
        return rnea(P, model, kin, zeros, zeros, True, inertials)

    with _patched(_derive_mod, "gravity_torques", rnea_gravity):
        out["gravity: RNEA(q, 0, 0)"] = _measure(model, ["gravity"])
    out["gravity: composite first moments (default)"] = _measure(model, ["gravity"])

    from ..symbolic import inertia_rotation

    with _patched(inertia_rotation, "axisymmetric", lambda b, A: False):
        out["M, C: always rotate composite inertias"] = _measure(model, ["mass_matrix", "coriolis_matrix"])
    out["M, C: skip the rotation of inertias symmetric about the joint axis (default)"] = _measure(
        model, ["mass_matrix", "coriolis_matrix"])

    out["final CSE: none"] = _measure(model, names, cse=False)
    sympy_cse = functools.partial(program_mod.cse, backend="sympy")
    with _patched(_lower_mod, "cse", sympy_cse):
        out["final CSE: sympy.cse"] = _measure(model, names)
    out["final CSE: SymEngine cse (default)"] = _measure(model, names)

    for name in names:
        for variant in getattr(derive(model), "variants", lambda n: ())(name):
            out[f"{name}: {variant}"] = _measure_variant(model, name, variant)

    from ..symbolic import regroup

    with _patched(regroup, "ENABLED", False):
        out["inertial parameters: as given"] = _measure(model, names)
    out["inertial parameters: regrouped onto the parents (default)"] = _measure(model, names)

    out["coefficient factoring: off"] = _measure(model, names, factor=False)
    out["coefficient factoring: c·a + c·b → c·(a + b) (default)"] = _measure(model, names)

    with _patched(program_mod.Program, "share_products", True):
        out["incremental CSE: + shared products"] = _measure(model, names)
    out["incremental CSE: whole right-hand sides (default)"] = _measure(model, names)
    return out
