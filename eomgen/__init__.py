"""eomgen: symbolic equations of motion for robot manipulators, emitted as NumPy, C, CasADi and Octave code.

The public API (``docs/api.md``)::

    import eomgen
    robot = eomgen.load_robot("robots/ur5.urdf", tip="tool0")
    d = eomgen.derive(robot, method="newton_euler", options=eomgen.DeriveOptions())
    d.routine("mass_matrix"); d.closed_form("gravity")
    files = eomgen.generate(robot, target="c", out="out/", real="float")
    mod = eomgen.numpy_module(robot)
    fast = eomgen.compiled_module(robot)
    fns = eomgen.casadi_functions(robot)
    report = eomgen.check(robot, samples=20)
"""

__version__ = "0.1.0"

import os as _os  # noqa: E402

# sympy's expression caches hold 1000 entries unless told otherwise; one 7-DOF derivation makes tens of thousands
# of expressions and takes about a fifth less CPU time with room for them (read once, when sympy is first imported).
_os.environ.setdefault("SYMPY_CACHE_SIZE", "100000")

from .errors import EomgenError, RobotFileError  # noqa: E402
from .robot import RobotModel, load_robot  # noqa: E402
from .symbolic.options import DeriveOptions  # noqa: E402
from .quantities import QUANTITIES  # noqa: E402
from .pipeline import Derivation, casadi_functions, check, derive, generate, numpy_module  # noqa: E402
from .targets import targets as available_targets  # noqa: E402
from .compiled import compiled_module  # noqa: E402

__all__ = [
    "__version__",
    "EomgenError",
    "RobotFileError",
    "RobotModel",
    "load_robot",
    "DeriveOptions",
    "QUANTITIES",
    "Derivation",
    "derive",
    "generate",
    "numpy_module",
    "compiled_module",
    "casadi_functions",
    "check",
    "available_targets",
]
