"""eomgen: symbolic equations of motion for robot manipulators, emitted as NumPy, C and CasADi code."""

__version__ = "0.1.0"

from .errors import EomgenError, RobotFileError  # noqa: E402
from .robot import RobotModel, load_robot  # noqa: E402

__all__ = ["__version__", "EomgenError", "RobotFileError", "RobotModel", "load_robot", "casadi_functions"]


def casadi_functions(path_or_model, numeric: bool = False, names=None) -> dict:
    """``{name: casadi.Function}`` of a robot file or model, built in-process (see :mod:`eomgen.casadi_api`).

    casadi is imported only when this is called, so ``import eomgen`` does not need it.
    """
    from .casadi_api import casadi_functions as build

    return build(path_or_model, numeric=numeric, names=names)
