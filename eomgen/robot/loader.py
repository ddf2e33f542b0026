"""Choose the robot-description reader by file type."""

from __future__ import annotations

from pathlib import Path

from ..errors import RobotFileError
from .model import RobotModel

_READERS = {}


def reader(*suffixes):
    """Register a reader function for the given file suffixes."""

    def register(fn):
        for s in suffixes:
            _READERS[s] = fn
        return fn

    return register


def load_robot(path, **options) -> RobotModel:
    """Load a robot description (DH YAML; other formats register a reader) into a :class:`RobotModel`."""
    from . import dh  # noqa: F401  (registers its reader)

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _READERS:
        known = ", ".join(sorted(_READERS))
        raise RobotFileError(path, f"unknown file type {suffix!r}; expected one of {known}")
    if not path.is_file():
        raise RobotFileError(path, "no such file")
    return _READERS[suffix](path, **options)


@reader(".yaml", ".yml")
def _read_dh(path, **options):
    from .dh import load_dh_yaml

    if options:
        raise RobotFileError(path, f"options {', '.join(sorted(options))} apply to URDF files only")
    return load_dh_yaml(path)
