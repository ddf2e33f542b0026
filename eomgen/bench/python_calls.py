"""Calls per second from Python: ``eomgen.compiled_module`` against Pinocchio's Python bindings and the NumPy module.

For each timed quantity: single-state calls cycling through 16 random states, and one batch of ``batch``
states (ours and the NumPy module: one call; Pinocchio: its function in a Python loop). The three are
measured one after another inside every repeat, so each repeat's ratio compares numbers taken side by side.
"""

from __future__ import annotations

import time

import numpy as np

from ..checks.suite import random_states, rel_error
from .native import PINOCCHIO_NAMES
from .peers import _pin

PEERS = {k: PINOCCHIO_NAMES[k] for k in ("inverse_dynamics", "mass_matrix", "gravity", "forward_dynamics", "coriolis_matrix")}
"""Our quantity → the Pinocchio function it is timed against (the ones with a Python binding of that name)."""


def _per_second(fn, calls: int) -> float:
    t0 = time.perf_counter()
    for k in range(calls):
        fn(k)
    return calls / (time.perf_counter() - t0)


def calls_per_second(compiled, numpy_mod, pm, n: int, calls: int, batch: int, repeats: int, seed: int = 0) -> dict:
    """``{quantity: {"single": {who: [calls/s per repeat]}, "batch": {who: [states/s per repeat]}}}`` plus the
    largest relative difference of our compiled functions from Pinocchio's (rnea, aba, gravity)."""
    pin = _pin()
    data = pm.createData()
    S = 16
    q, qd, qdd, tau = random_states(n, batch, seed)
    args = {"inverse_dynamics": (q, qd, qdd), "mass_matrix": (q,), "gravity": (q,), "forward_dynamics": (q, qd, tau),
            "coriolis_matrix": (q, qd)}
    out, agreement = {}, 0.0
    for name, peer_name in PEERS.items():
        if not hasattr(compiled, name):
            continue
        peer = getattr(pin, peer_name)
        a = args[name]
        rows = [tuple(x[s] for x in a) for s in range(S)]
        ours_fn, numpy_fn = getattr(compiled, name), getattr(numpy_mod, name)
        if name in ("inverse_dynamics", "forward_dynamics", "gravity"):
            for s in range(4):
                agreement = max(agreement, rel_error(ours_fn(*rows[s]), np.array(peer(pm, data, *rows[s]))))
        single = {"compiled": [], "pinocchio": [], "numpy": []}
        batched = {"compiled": [], "pinocchio": [], "numpy": []}
        for _ in range(repeats):
            single["compiled"].append(_per_second(lambda k: ours_fn(*rows[k % S]), calls))
            single["pinocchio"].append(_per_second(lambda k: peer(pm, data, *rows[k % S]), calls))
            single["numpy"].append(_per_second(lambda k: numpy_fn(*rows[k % S]), max(1, calls // 10)))
            t0 = time.perf_counter()
            ours_fn(*a)
            batched["compiled"].append(batch / (time.perf_counter() - t0))
            batched["pinocchio"].append(_per_second(lambda k: peer(pm, data, *(x[k] for x in a)), batch))
            t0 = time.perf_counter()
            numpy_fn(*a)
            batched["numpy"].append(batch / (time.perf_counter() - t0))
        out[name] = {"pinocchio_function": peer_name, "single": single, "batch": batched}
    return {"functions": out, "batch": batch, "calls": calls, "agreement_with_pinocchio": agreement}
