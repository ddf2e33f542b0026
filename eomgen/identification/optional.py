"""The optional packages of the ``identify`` extra (SciPy, cvxpy), imported with one clear error when missing."""

from __future__ import annotations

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
