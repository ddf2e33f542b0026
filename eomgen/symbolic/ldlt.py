"""Fixed-size symbolic LDLᵀ factorisation and solve (no pivoting, no allocation in generated code).

M is symmetric positive definite for a physical robot, so LDLᵀ without pivoting is stable enough; entries
that are structurally zero in M stay out of the program.
"""

from __future__ import annotations

import sympy as sp

from .program import Program


def ldlt_solve(P: Program, M, b):
    """x with M x = b, as temporaries of ``P``; ``M`` is n x n nested lists, ``b`` a list."""
    n = len(b)
    L = [[sp.S.Zero] * n for _ in range(n)]
    D, Dinv = [None] * n, [None] * n
    for j in range(n):
        D[j] = P.let(M[j][j] - sum(L[j][k] ** 2 * D[k] for k in range(j)))
        Dinv[j] = P.let(1 / D[j])
        for i in range(j + 1, n):
            L[i][j] = P.let((M[i][j] - sum(L[i][k] * L[j][k] * D[k] for k in range(j))) * Dinv[j])
    y = [None] * n
    for i in range(n):
        y[i] = P.let(b[i] - sum(L[i][k] * y[k] for k in range(i)))
    x = [None] * n
    for i in reversed(range(n)):
        x[i] = P.let(y[i] * Dinv[i] - sum(L[k][i] * x[k] for k in range(i + 1, n)))
    return x
