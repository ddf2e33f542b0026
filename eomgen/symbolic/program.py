"""Incremental common-subexpression elimination: a straight-line program built as the derivation runs.

Every non-trivial intermediate quantity of a recursion is replaced by a temporary symbol the moment it is
created (as SymPyBotics does), so expressions never swell: each right-hand side stays a short sum of
products of earlier temporaries. Identical right-hand sides are hash-consed onto one temporary.
"""

from __future__ import annotations

import sympy as sp


def is_trivial(e: sp.Expr) -> bool:
    """Atoms, and a number times an atom, are cheaper inline than as a temporary."""
    if e.is_Atom:
        return True
    if e.is_Mul and len(e.args) == 2 and e.args[0].is_Number and e.args[1].is_Atom:
        return True
    return False


class Program:
    """An append-only list of assignments ``temporary = expression``."""

    def __init__(self, prefix: str = "_x"):
        self.prefix = prefix
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self._cache: dict[sp.Expr, sp.Symbol] = {}

    def let(self, e) -> sp.Expr:
        """Return ``e`` itself if trivial, else a temporary standing for it."""
        e = sp.sympify(e)
        if is_trivial(e):
            return e
        hit = self._cache.get(e)
        if hit is not None:
            return hit
        neg = self._cache.get(-e)
        if neg is not None:
            return -neg
        sym = sp.Symbol(f"{self.prefix}{len(self.assignments)}", real=True)
        self.assignments.append((sym, e))
        self._cache[e] = sym
        return sym

    def vec(self, v):
        return [self.let(x) for x in v]

    def mat(self, m):
        return [[self.let(x) for x in row] for row in m]


def substitute_all(assignments, exprs):
    """Back-substitute every temporary (used for closed forms and for independent checks)."""
    full: dict[sp.Symbol, sp.Expr] = {}
    for sym, rhs in assignments:
        full[sym] = rhs.xreplace(full)
    return [sp.sympify(e).xreplace(full) for e in exprs]
