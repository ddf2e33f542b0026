"""Small 3-vector and 3x3 helpers on plain lists of SymPy expressions (much faster than sympy.Matrix)."""

from __future__ import annotations


def add(*vs):
    return [sum(c) for c in zip(*vs)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def scale(k, v):
    return [k * x for x in v]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def matvec(R, v):
    return [dot(row, v) for row in R]


def matTvec(R, v):
    return [sum(R[r][c] * v[r] for r in range(3)) for c in range(3)]


def matmul(A, B):
    return [[sum(A[r][k] * B[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def transpose(A):
    return [[A[c][r] for c in range(3)] for r in range(3)]


def skew(v):
    return [[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]


def eye3():
    return [[1 if r == c else 0 for c in range(3)] for r in range(3)]


def tolist(m):
    """A sympy Matrix (3x1 or 3x3) as nested lists."""
    if m.shape[1] == 1:
        return [m[k] for k in range(m.shape[0])]
    return [[m[r, c] for c in range(m.shape[1])] for r in range(m.shape[0])]
