"""eomgen: symbolic equations of motion for robot manipulators, emitted as NumPy, C and CasADi code."""

__version__ = "0.1.0"

from .errors import EomgenError, RobotFileError  # noqa: E402
from .robot import RobotModel, load_robot  # noqa: E402

__all__ = ["__version__", "EomgenError", "RobotFileError", "RobotModel", "load_robot"]
