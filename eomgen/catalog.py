"""Where robot files are: the robots shipped in the package ``eomgen.robots``, the URDFs of example-robot-data
(when installed), and the robot files named on a command line (files or directories). ``eomgen robots`` prints
:func:`robots_text`."""

from __future__ import annotations

import importlib.metadata
from importlib import resources
from pathlib import Path

from .errors import EomgenError, install_extra

ERD_ROBOTS = "cmeel.prefix/share/example-robot-data/robots"
"""Where the example-robot-data wheel (``pip install example-robot-data``) puts its ``robots/`` tree, relative to
the distribution's install location (``site-packages``)."""


def shipped_dir() -> Path:
    """The folder of the shipped robot files (``robots/`` in the repository, the data package ``eomgen.robots``)."""
    return Path(str(resources.files("eomgen.robots")))


def robot_files(sources=None) -> list[Path]:
    """The robot descriptions (DH YAML and URDF) named by ``sources``: a file, a directory (its robot files) or a
    list of them; None: the shipped robots. Sorted by name within a directory; a missing path or a directory
    without robot files is an :class:`EomgenError`."""
    from .robot.loader import robot_suffixes

    suffixes = robot_suffixes()
    if sources is None:
        sources = [shipped_dir()]
    elif isinstance(sources, (str, Path)):
        sources = [sources]
    out = []
    for source in sources:
        path = Path(source)
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.suffix.lower() in suffixes and p.is_file())
            if not found:
                raise EomgenError(f"{path}: no robot files ({' or '.join('*' + s for s in suffixes)}) in this directory")
            out += found
        elif path.is_file():
            if path.suffix.lower() not in suffixes:
                raise EomgenError(f"{path}: expected a robot file ({' or '.join(suffixes)}) or a directory of them")
            out.append(path)
        else:
            raise EomgenError(f"{path}: no such file or directory; expected a robot file or a directory of robot files")
    return out


def example_robot_data_dir() -> Path | None:
    """example-robot-data's ``robots/`` folder, or None when it is not installed."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    path = Path(str(dist.locate_file(ERD_ROBOTS)))
    return path if path.is_dir() else None


def example_robot_data_urdfs() -> list[Path]:
    """Every URDF of example-robot-data, sorted by path (empty when it is not installed)."""
    root = example_robot_data_dir()
    return sorted(root.rglob("*.urdf")) if root is not None else []


def robots_text() -> str:
    """The ``eomgen robots`` listing: shipped robot files, then example-robot-data's URDFs, with paths."""
    shipped = robot_files()
    lines = [f"shipped with eomgen ({shipped_dir()}):"] + [f"  {p.name}" for p in shipped]
    root = example_robot_data_dir()
    if root is None:
        lines.append(f"example-robot-data: not installed (pip install example-robot-data, or {install_extra('bench')})")
    else:
        urdfs = example_robot_data_urdfs()
        lines.append(f"example-robot-data ({root}), {len(urdfs)} URDFs:")
        lines += [f"  {p}" for p in urdfs]
    return "\n".join(lines) + "\n"
