"""Base (minimal) parameters: the b combinations β of the standard parameters π with τ = Y_b(q, q̇, q̈) β.

Two steps (Khalil & Gautier's approach, then Gautier's numerical method as the judge):

1. **Symbolic regrouping.** Each link's standard parameters, as symbols, are carried into its body frame and
   regrouped by the first-order rules of :mod:`eomgen.symbolic.regroup` (what a joint's own motion leaves
   unchanged moves to the parent; what the base's first joint cannot see disappears). Every body-frame entry
   that is not identically zero is a candidate: a linear combination of π whose coefficients are expressions in
   the robot's geometry (``Izz2 + a2**2*m3 + …``), valid for any value of its symbolic parameters. The drive
   parameters are candidates of their own.
2. **Numerical confirmation.** The regressor columns of the candidates (body-frame columns, the drives' q̈, q̇,
   sign(q̇)) are evaluated at random states, scaled and reduced greedily in order (modified Gram–Schmidt): a
   column that adds no rank is folded into the kept ones with the least-squares coefficients, so β stays exact
   where the rules leave a dependency (e.g. a rotor inertia of the first joint, which moves exactly like that
   link's inertia about its axis). b must equal the rank of the standard regressor stacked the same way.
   Folded coefficients are numbers at the parameters' defaults (:attr:`BaseParameters.folded` lists them).

The kept candidates are the base parameters: ``base_regressor`` is the regressor of their columns and
``inverse_dynamics_base`` the Newton–Euler recursion with them as the (sparse) inertial parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
import sympy as sp

from ..robot.model import RobotModel
from ..symbolic import regroup as regrouping
from ..symbolic.kinematics import Kinematics
from ..symbolic.program import Program
from ..symbolic.regressor import body_regressor, drive_columns
from .parameters import DRIVE, INERTIAL, body_map, pack, standard_parameter_names, unpack

SAMPLES = 40
"""Random states stacked for the rank decisions (each gives n rows)."""
RANK_TOL = 1e-9
"""A scaled column adds rank when its residual after the kept columns exceeds this fraction of its norm."""


@dataclass(frozen=True)
class Column:
    """One base parameter's regressor column: body ``body``'s body-frame entry ``entry`` (0..9, in
    :data:`~.parameters.INERTIAL` order), or joint ``body``'s drive parameter ``entry`` (0..2) when ``drive``."""

    body: int
    entry: int
    drive: bool = False


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of one robot: names, combinations, regressor columns."""

    standard: tuple[str, ...]
    """The names of π (:func:`~.parameters.standard_parameter_names`)."""
    symbols: tuple[sp.Symbol, ...]
    """Symbols standing for π in :attr:`combinations` (not the robot's own parameter symbols)."""
    combinations: tuple[sp.Expr, ...]
    """β_k as a linear expression in :attr:`symbols`, coefficients in the robot's parameters."""
    columns: tuple[Column, ...]
    folded: tuple[str, ...]
    """Candidates found dependent numerically and folded into the kept ones (empty when the rules sufficed)."""
    rank: int
    """Rank of the standard regressor stacked over random states (= b, checked)."""

    @property
    def count(self) -> int:
        return len(self.combinations)

    @cached_property
    def names(self) -> tuple[str, ...]:
        """Each β_k as readable text (``Izz2 + 0.0929*m3 + Ia1``), the ``BASE_PARAMETERS`` of generated code."""
        return tuple(combination_text(c, self.symbols, self.standard, self.lead(k)) for k, c in enumerate(self.combinations))

    def lead(self, k: int) -> int | None:
        """Index in π of the parameter β_k is named after (its column's own entry, if its coefficient is 1)."""
        col = self.columns[k]
        n = len(self.symbols) // 13
        index = 10 * n + 3 * col.body + col.entry if col.drive else 10 * col.body + col.entry
        return index if coefficients(self.combinations[k], self.symbols).get(index) == 1 else None

    def matrix(self, values: dict | None = None) -> np.ndarray:
        """The b x 13n matrix with β = matrix @ π, the robot's parameters at ``values`` (default: none needed)."""
        values = values or {}
        out = np.zeros((len(self.combinations), len(self.symbols)))
        for k, c in enumerate(self.combinations):
            for index, coef in coefficients(c, self.symbols).items():
                out[k, index] = float(sp.sympify(coef).xreplace(values))
        return out


def _coefficient_text(c: sp.Expr) -> str:
    c = sp.nsimplify(c) if c.is_Float and abs(c - round(float(c))) < 1e-12 * max(1.0, abs(float(c))) else c
    if c.is_Float:
        return repr(float(f"{float(c):.12g}"))
    return sp.sstr(c)


def coefficients(expr: sp.Expr, symbols) -> dict[int, sp.Expr]:
    """{index in ``symbols``: coefficient} of ``expr``, linear in ``symbols`` (coefficients free of them)."""
    index = {s: k for k, s in enumerate(symbols)}
    out: dict[int, sp.Expr] = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        factors = sp.Mul.make_args(term)
        hits = [f for f in factors if f in index]
        if len(hits) != 1:
            raise ValueError(f"not linear in the parameters: {term}")
        k = index[hits[0]]
        out[k] = out.get(k, sp.S.Zero) + sp.Mul(*[f for f in factors if f is not hits[0]])
    return {k: c for k, c in out.items() if c != 0}


def combination_text(expr: sp.Expr, symbols, names, lead: int | None = None) -> str:
    """``expr`` (linear in ``symbols``) as ``name`` terms: ``Izz2 + a2**2*m3 - 0.5*mcx3``; the term of
    ``symbols[lead]`` (the parameter the combination is named after) first."""
    coef = coefficients(expr, symbols)
    parts = []
    order = sorted(coef)
    if lead is not None and lead in coef:
        order.remove(lead)
        order.insert(0, lead)
    for k in order:
        name = names[k]
        c = coef[k] if coef[k].is_Number else sp.factor(coef[k])
        if c == 1:
            term, sign = name, "+"
        elif c == -1:
            term, sign = name, "-"
        else:
            negative = c.could_extract_minus_sign()
            text = _coefficient_text(-c if negative else c)
            if c.is_Add or (not c.is_Atom and not c.is_Mul and not c.is_Pow):
                text = f"({text})"
            term, sign = f"{text}*{name}", "-" if negative else "+"
        parts.append((sign, term))
    if not parts:
        return "0"
    first_sign, first = parts[0]
    out = ("-" if first_sign == "-" else "") + first
    return out + "".join(f" {s} {t}" for s, t in parts[1:])


def _numeric_columns(model: RobotModel, columns, rng):
    """The candidate columns and the full standard regressor, stacked over :data:`SAMPLES` random states."""
    numeric = model.numeric()
    n = model.dof
    q = sp.symbols(f"q1:{n + 1}", real=True)
    qd = sp.symbols(f"qd1:{n + 1}", real=True)
    qdd = sp.symbols(f"qdd1:{n + 1}", real=True)
    P = Program()
    kin = Kinematics(P, numeric, q)
    Yb = body_regressor(P, numeric, kin, qd, qdd)
    flat = [Yb[j][i][e] for j in range(n) for i in range(n) for e in range(10)]
    flat += [x for row in drive_columns(numeric, qd, qdd) for x in row]  # q̈_j, q̇_j, sign(q̇_j) (or tanh)
    f = sp.lambdify([q, qd, qdd], flat, modules="numpy", cse=lambda exprs: (P.assignments, exprs))
    Q = rng.uniform(-np.pi, np.pi, (SAMPLES, n))
    V, A = rng.normal(size=(SAMPLES, n)), rng.normal(size=(SAMPLES, n))
    body = np.empty((SAMPLES, n, n, 10))
    drives = np.zeros((SAMPLES, n, n, 3))
    for k in range(SAMPLES):
        values = np.array(f(Q[k], V[k], A[k]), dtype=float)
        body[k] = values[:10 * n * n].reshape(n, n, 10)
        drives[k, np.arange(n), np.arange(n)] = values[10 * n * n:].reshape(n, 3)
    cand = np.stack([drives[:, :, c.body, c.entry] if c.drive else body[:, :, c.body, c.entry] for c in columns], -1)
    maps = [np.array(body_map(b.frame), dtype=float) for b in numeric.bodies]
    std = np.concatenate([body[:, :, i, :] @ maps[i] for i in range(n)] + [drives.reshape(SAMPLES, n, 3 * n)], -1)
    return cand.reshape(SAMPLES * n, -1), std.reshape(SAMPLES * n, -1)


def _unit_columns(W):
    """W with unit columns; columns that are round-off (norm ≤ 1e-10 of the largest) become exact zeros."""
    norms = np.linalg.norm(W, axis=0)
    keep = norms > 1e-10 * (norms.max() if norms.size else 1.0)
    return np.where(keep, W / np.where(keep, norms, 1.0), 0.0)


def _rank(W) -> int:
    W = _unit_columns(W)
    s = np.linalg.svd(W, compute_uv=False)
    return int((s > RANK_TOL * max(s[0], 1.0) * max(W.shape)).sum()) if s.size else 0


def _greedy(W):
    """Indices of the columns of W kept in order (each adds rank) and, for the others, the least-squares
    coefficients on the kept ones."""
    norms = np.linalg.norm(W, axis=0)
    scale = norms.max() if norms.size else 1.0
    basis, kept = [], []
    for k in range(W.shape[1]):
        if norms[k] <= RANK_TOL * scale:
            continue
        v = W[:, k] / norms[k]
        for _ in range(2):  # re-orthogonalised modified Gram–Schmidt
            for u in basis:
                v = v - (u @ v) * u
        r = np.linalg.norm(v)
        if r > RANK_TOL * 1e3:
            basis.append(v / r)
            kept.append(k)
    folded = {}
    if kept:
        K = W[:, kept]
        for k in range(W.shape[1]):
            if k not in kept:
                coef = np.linalg.lstsq(K, W[:, k], rcond=None)[0]
                folded[k] = coef
    return kept, folded


def _round(c: float):
    """A folded coefficient as a sympy number (integers exact; the rest kept to 15 significant digits)."""
    if abs(c - round(c)) < 1e-9 * max(1.0, abs(c)):
        return sp.Integer(round(c))
    return sp.Float(float(f"{c:.15g}"), 15)


@lru_cache(maxsize=32)
def base_parameters_of(model: RobotModel) -> BaseParameters:
    """The base parameters of ``model`` (cached per model)."""
    n = model.dof
    names = standard_parameter_names(n)
    symbols = tuple(sp.Dummy(name, real=True) for name in names)
    inertials = []
    for i, b in enumerate(model.bodies):
        link = sp.Matrix(symbols[10 * i:10 * i + 10])
        inertials.append(unpack(list(body_map(b.frame) * link)))
    inertials = [(m, list(h), [list(r) for r in I]) for m, h, I in inertials]
    grouped = regrouping.regroup(model, inertials, exact=True)
    columns, exprs = [], []
    for i, (m, h, I) in enumerate(grouped):
        for e, x in enumerate(pack(m, h, I)):
            x = sp.expand(x)
            if x != 0:
                columns.append(Column(i, e))
                exprs.append(x)
    for j in range(n):
        for e in range(len(DRIVE)):
            columns.append(Column(j, e, drive=True))
            exprs.append(symbols[10 * n + 3 * j + e])
    W, std = _numeric_columns(model, columns, np.random.default_rng(20240521))
    scale = np.maximum(np.linalg.norm(W, axis=0), 1e-300)
    kept, folded = _greedy(W / scale)
    rank = _rank(std)
    if len(kept) != rank:
        raise AssertionError(f"{model.source}: {len(kept)} base parameters after regrouping but the regressor has rank {rank}")
    combos = {k: exprs[k] for k in kept}
    for k, coef in folded.items():
        for c, k_kept in zip(coef, kept):
            # W[:, k] = Σ coef·W[:, kept] on scaled columns: β_kept += coef · scale_k / scale_kept · g_k
            value = c * scale[k] / scale[k_kept]
            if abs(value) > 1e-10:
                combos[k_kept] = combos[k_kept] + _round(value) * exprs[k]
    folded_names = tuple(combination_text(exprs[k], symbols, names) for k in sorted(folded) if np.abs(folded[k]).max() > 1e-10)
    return BaseParameters(names, symbols, tuple(sp.expand(combos[k]) for k in kept), tuple(columns[k] for k in kept),
                          folded_names, rank)
