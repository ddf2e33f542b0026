"""Lowering several routines at once, one worker process per core.

Deriving and lowering a quantity is pure sympy work on one core; the quantities of a module are independent,
so :func:`lower_all` derives and lowers them in forked worker processes (the costliest quantities are handed
out first) and the parent keeps the routines. The result is the same as lowering them
one after another: each worker runs the same deterministic passes.

Sympy expressions are sent back as a table of nodes (class, argument indices) rebuilt with the constructors'
no-evaluation paths, so the parent gets structurally identical expressions without re-running sympy's
canonicalisation (plain pickling would rebuild every sum and product through ``Add``/``Mul``). ``EOMGEN_JOBS``
sets the number of workers (``1``: no worker processes).
"""

from __future__ import annotations

import io
import multiprocessing
import os
import pickle
from concurrent.futures import ProcessPoolExecutor

import sympy as sp
from sympy.core.operations import AssocOp

COSTLIEST_FIRST = ("forward_dynamics", "all_dynamics", "coriolis_matrix", "inverse_dynamics", "mass_matrix",
                   "ee_jacobian", "ee_pose", "gravity")
"""The order quantities are handed to workers (roughly their derivation and lowering cost, highest first)."""

MIN_DOF = 3
"""Smaller robots lower faster than a worker process starts."""

_IN_WORKER = False
_WORK = None  # the Derivation a forked worker lowers from


def jobs() -> int:
    """Worker processes to use: ``EOMGEN_JOBS`` if set, else the usable cores (1 inside a worker)."""
    if _IN_WORKER:
        return 1
    value = os.environ.get("EOMGEN_JOBS", "").strip()
    if value.isdigit() and int(value) >= 1:
        return int(value)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def lower_all(derivation, names) -> None:
    """Lower every routine of ``names`` the derivation does not have yet (in parallel where it pays)."""
    todo = [n for n in sorted(names, key=_rank) if (n, None) not in derivation._routines]
    workers = min(jobs(), len(todo))
    if workers < 2 or derivation.model.dof < MIN_DOF or "fork" not in multiprocessing.get_all_start_methods():
        return
    global _WORK
    _WORK = derivation
    try:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                 initializer=_mark_worker) as pool:
            for name, data in zip(todo, pool.map(_lower_one, todo)):
                derivation._routines[(name, None)] = loads(data)
    finally:
        _WORK = None


def _rank(name: str) -> int:
    return COSTLIEST_FIRST.index(name) if name in COSTLIEST_FIRST else -1


def _mark_worker():
    global _IN_WORKER
    _IN_WORKER = True


def _lower_one(name: str) -> bytes:
    return dumps(_WORK.routine(name))


# ---------------------------------------------------------------- sympy expressions as a node table
class _Pickler(pickle.Pickler):
    def __init__(self, file):
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self.table: list = []
        self.ids: dict = {}

    def persistent_id(self, obj):
        if isinstance(obj, sp.Basic) and obj.args:
            return self.node(obj)
        return None

    def node(self, e) -> int:
        k = self.ids.get(e)
        if k is None:
            entry = (type(e), tuple(self.node(a) for a in e.args)) if e.args else (None, e)
            k = self.ids[e] = len(self.table)
            self.table.append(entry)
        return k


def dumps(obj) -> bytes:
    """``obj`` pickled with its sympy expressions as a node table (see the module docstring)."""
    body = io.BytesIO()
    p = _Pickler(body)
    p.dump(obj)
    return pickle.dumps((p.table, body.getvalue()), protocol=pickle.HIGHEST_PROTOCOL)


def _build(cls, args):
    if issubclass(cls, AssocOp):
        return cls._from_args(args)
    if cls is sp.Pow or issubclass(cls, sp.Function):
        return cls(*args, evaluate=False)
    return cls(*args)


def loads(data: bytes):
    """The inverse of :func:`dumps`."""
    table, body = pickle.loads(data)
    nodes: list = []
    for cls, payload in table:
        nodes.append(payload if cls is None else _build(cls, [nodes[i] for i in payload]))
    u = pickle.Unpickler(io.BytesIO(body))
    u.persistent_load = nodes.__getitem__
    return u.load()
