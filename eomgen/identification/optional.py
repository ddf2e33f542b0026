"""The optional packages of the ``identify`` extra (SciPy, cvxpy, threadpoolctl), imported with one clear error
when missing."""

from __future__ import annotations

import contextlib
import importlib

from ..errors import EomgenError

INSTALL = 'pip install -e ".[identify]"'


def require(module: str, purpose: str):
    """``importlib.import_module(module)``, or an :class:`EomgenError` naming ``purpose`` and the install command."""
    try:
        return importlib.import_module(module)
    except ImportError:
        package = module.split(".")[0]
        raise EomgenError(f"{purpose} needs {package}, which is not installed; install it with: {INSTALL} "
                          f"(in the eomgen source folder) or pip install {package}") from None


def single_threaded():
    """A context in which BLAS/LAPACK use one thread (``threadpoolctl``; a no-op without it). The optimisers work
    on small matrices, where a multi-threaded BLAS on a busy machine is up to a hundred times slower."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)
