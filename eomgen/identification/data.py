"""Measurement and trajectory CSV files for identification, read as the one CSV layout family
(:mod:`eomgen.csvio`: ``t``, ``q1..qn``, ``qd1..qdn``, ``qdd1..qddn``, ``tau1..taun``, extras)."""

from __future__ import annotations

import numpy as np

from ..csvio import read_csv


def joint_columns(path, n: int, kinds, what: str = "CSV file") -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(t, {kind: (N, n) array}) of the columns ``t`` and ``<kind>1..<kind>n`` for each of ``kinds`` (e.g.
    ("q", "qd", "qdd", "tau")); every problem is one error naming the file, the line and the column."""
    series = read_csv(path, n, required=tuple(kinds), what=what)
    return series.t, {kind: getattr(series, kind) for kind in kinds}
