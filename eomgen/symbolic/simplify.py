"""Closed forms: back-substitute the temporaries and simplify, cheap steps first.

Used for small robots, for display and for the textbook oracles; generated code never needs it.
"""

from __future__ import annotations

import sympy as sp

from .program import substitute_all


def simplify_entry(e: sp.Expr) -> sp.Expr:
    """expand → trigsimp (sin² + cos² = 1 and angle sums), then collect the result compactly."""
    e = sp.expand(e)
    if e == 0:
        return e
    e = sp.trigsimp(e)
    e = sp.expand(e)
    return sp.factor_terms(e)


def closed_form(assignments, outputs: sp.Matrix, simplify=True) -> sp.Matrix:
    flat = substitute_all(assignments, list(outputs))
    if simplify:
        flat = [simplify_entry(e) for e in flat]
    return sp.Matrix(outputs.shape[0], outputs.shape[1], flat)
