"""Reading measurement and trajectory CSV files (the ``eomgen torques`` layout), in one place.

A file has a header row of column names and one row of numbers per sample. :func:`read_columns` returns the
named columns; :func:`joint_columns` picks ``t`` and the per-joint groups ``q1..qn``, ``qd1..qdn``, ... of the
kinds asked for. Every problem is one :class:`~eomgen.errors.EomgenError` naming the file, the line or column
and what was expected.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import EomgenError, one_line

MAX_ROWS = 1_000_000
"""Most data rows read from one file."""


def read_columns(path) -> dict[str, np.ndarray]:
    """``{column name: values}`` of a CSV file with a header row; all values finite numbers."""
    path = Path(path)
    where = one_line(str(path))
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header is None:
                raise EomgenError(f"{where}: the file is empty; expected a header row such as t,q1,...")
            header = [h.strip() for h in header]
            if len(set(header)) != len(header):
                raise EomgenError(f"{where}: line 1: column names repeat; expected each column once")
            rows = []
            for k, row in enumerate(reader, start=2):
                if not row or all(not c.strip() for c in row):
                    continue
                if len(row) != len(header):
                    raise EomgenError(f"{where}: line {k}: expected {len(header)} comma-separated values, got {len(row)}")
                try:
                    values = [float(c) for c in row]
                except ValueError:
                    raise EomgenError(f"{where}: line {k}: expected numbers, got {one_line(','.join(row))[:200]}") from None
                if not all(np.isfinite(values)):
                    raise EomgenError(f"{where}: line {k}: expected finite numbers (no nan or inf)")
                rows.append(values)
                if len(rows) > MAX_ROWS:
                    raise EomgenError(f"{where}: more than {MAX_ROWS} data rows")
    except OSError as exc:
        raise EomgenError(f"{where}: cannot read the file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise EomgenError(f"{where}: the file is not UTF-8 text; expected a CSV file") from None
    except csv.Error as exc:
        raise EomgenError(f"{where}: not a valid CSV file ({exc})") from None
    if not rows:
        raise EomgenError(f"{where}: no data rows after the header")
    data = np.array(rows, dtype=float)
    return {name: data[:, k] for k, name in enumerate(header)}


def joint_columns(path, n: int, kinds, columns=None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(t, {kind: (N, n) array}) of the columns ``t`` and ``<kind>1..<kind>n`` for each of ``kinds`` (e.g.
    ("q", "qd", "qdd", "tau")); times must increase strictly."""
    columns = read_columns(path) if columns is None else columns
    wanted = ["t"] + [f"{kind}{i + 1}" for kind in kinds for i in range(n)]
    missing = [c for c in wanted if c not in columns]
    if missing:
        raise EomgenError(
            f"{one_line(str(path))}: missing column(s) {', '.join(missing[:8])}{' ...' if len(missing) > 8 else ''}; "
            f"expected the columns {','.join(wanted)} (header of line 1)"
        )
    t = columns["t"]
    if np.any(np.diff(t) <= 0):
        raise EomgenError(f"{one_line(str(path))}: column t: expected strictly increasing times")
    return t, {kind: np.column_stack([columns[f"{kind}{i + 1}"] for i in range(n)]) for kind in kinds}
