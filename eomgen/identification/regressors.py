"""The regressors identification works with, as plain callables on NumPy arrays.

:class:`Regressors` bundles, for one robot at its default geometry: the base regressor ``base(q, q̇, q̈)`` →
(N, n, b) with τ = Y_b β, the standard regressor ``standard(q, q̇, q̈)`` → (N, n, 13n) with τ = Y π, the
matrix K of β = K π, the base and standard parameter names and the robot file's π. :meth:`Regressors.of`
takes them from the generated NumPy code (``base_regressor``, ``inverse_dynamics_regressor``) and
:mod:`eomgen.identification.base`; the excitation, estimation and physical-consistency code only sees
the callables, so any other source of regressors (a test oracle) plugs in the same way.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Regressors:
    n: int
    names: tuple[str, ...]
    """Base parameter names (``BASE_PARAMETERS``)."""
    standard_names: tuple[str, ...]
    matrix: np.ndarray
    """K (b × 13n): β = K π."""
    standard_values: np.ndarray
    """π of the robot file."""
    base: Callable
    standard: Callable | None

    @property
    def count(self) -> int:
        return len(self.names)

    @property
    def base_values(self) -> np.ndarray:
        """β of the robot file."""
        return self.matrix @ self.standard_values

    @classmethod
    def of(cls, model, standard: bool = True) -> "Regressors":
        """The regressors of ``model`` from its generated NumPy code (parameters at their defaults); without
        ``standard`` only the base regressor is generated (``standard`` is then None)."""
        from ..pipeline import numpy_module
        from .base import base_parameters_of
        from .parameters import standard_parameter_names, standard_parameter_values

        names = ["inverse_dynamics_regressor", "base_regressor"] if standard else ["base_regressor"]
        module = numpy_module(model, numeric=True, names=names)
        base = base_parameters_of(model)
        return cls(
            n=model.dof,
            names=tuple(base.names),
            standard_names=tuple(standard_parameter_names(model)),
            matrix=np.asarray(base.matrix(model.defaults()), dtype=float),
            standard_values=np.asarray(standard_parameter_values(model), dtype=float),
            base=module.base_regressor,
            standard=module.inverse_dynamics_regressor if standard else None,
        )


def stacked(Y) -> np.ndarray:
    """(N, n, k) per-sample regressors as one (N·n, k) matrix, joint rows of a sample together."""
    Y = np.asarray(Y, dtype=float)
    return Y.reshape(-1, Y.shape[-1])
