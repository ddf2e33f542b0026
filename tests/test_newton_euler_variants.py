"""Both Newton–Euler variants of inverse dynamics, each lowered on its own, against the numeric reference.

The emitted ``inverse_dynamics`` and ``inverse_dynamics_base`` are whichever variant has fewer operations, so
without this test the variant not chosen for a robot would go unchecked. ``rnea`` forms ω̇ × h + ω × (ω × h)
and I ω̇ + ω × (I ω) with cross products; ``rnea_khalil`` uses Khalil's U = [ω̇]× + [ω]×[ω]× for the first
moments and the origin accelerations and groups Euler's equation by inertia entry (Khalil & Dombre,
*Modeling, Identification and Control of Robots*, §9.5). The reference is the plain-NumPy RNEA with the
robot's own inertials (:class:`eomgen.checks.reference.ReferenceDynamics`).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from conftest import ROBOT_FILES, shipped_model

ROBOTS = [p.stem for p in ROBOT_FILES] + ["ur5", "panda_arm"]
VARIANTS = ["rnea", "rnea_khalil"]
TOL = 1e-10


def _model(name):
    from eomgen import load_robot
    from conftest import ROOT

    if name in ("ur5", "panda_arm"):
        return load_robot(ROOT / "robots" / f"{name}.urdf")
    return shipped_model(name)


@functools.lru_cache(maxsize=None)
def _module(name: str, variant: str):
    from eomgen import derive
    from eomgen.ir.module import module_of
    from eomgen.targets import target
    from eomgen.targets.base import load_module

    model = _model(name)
    d = derive(model)
    routines = [d.routine("inverse_dynamics", variant), d.routine("standard_parameters"),
                d.routine("base_parameters"), d.routine("inverse_dynamics_base", variant)]
    for r in (routines[0], routines[3]):
        assert r.meta["variant"] == variant
    (text,) = target("numpy").files(module_of(model, routines)).values()
    return model, load_module(text, f"{name}_ne_{variant}")


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, float(np.max(np.abs(b)))))


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", ROBOTS)
def test_variant_matches_reference(name, variant):
    from eomgen.checks.reference import ReferenceDynamics

    model, mod = _module(name, variant)
    ref = ReferenceDynamics(model)
    p = tuple(np.array([float(par.default) for par in model.parameters]) for _ in [0] if model.parameters)
    beta = mod.base_parameters(mod.standard_parameters(*p), *p)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, model.dof), rng.normal(size=model.dof), rng.normal(size=model.dof)
        tau = ref.rnea(q, qd, qdd)
        assert _rel(mod.inverse_dynamics(q, qd, qdd, *p), tau) < TOL, (name, variant)
        assert _rel(mod.inverse_dynamics_base(q, qd, qdd, beta, *p), tau) < TOL, (name, variant)


def test_grouped_euler_equation_saves_multiplications_on_the_puma_base_torque():
    """With base parameters (sparse inertias, no masses) the grouped Euler equation needs one multiplication per
    non-zero inertia entry and component: the Khalil variant beats the cross-product one by over 15 % (it was
    level before the grouping)."""
    from eomgen import derive

    d = derive(shipped_model("saha_puma"), numeric=True)
    counts = d.routine("inverse_dynamics_base").meta["variant_ops"]
    assert counts["rnea_khalil"].mul < 0.85 * counts["rnea"].mul
