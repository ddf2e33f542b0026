"""Rebuild the checked-in ``generated/`` tree: C (double) and NumPy code of every shipped robot (YAML and URDF).

``expected_files(robots)`` is pure ({relative path: text}); ``regenerate(out, robots)`` writes it and removes
stale files under ``out/c`` and ``out/numpy``. ``robots`` is a robot file, a directory or a list of them
(:func:`.catalog.robot_files`); default: the shipped robots of the package ``eomgen.robots``, so
``eomgen regenerate generated`` works from any directory. ``tests/test_generated_fresh.py`` fails when the
checked-in files differ from what this produces.
"""

from __future__ import annotations


# (sub-directory, target) pairs written for each robot, with default options (symbolic parameters kept, double).
TARGETS = (("c", "c"), ("numpy", "numpy"))


def expected_files(robots=None, progress=None) -> dict[str, str]:
    """``{"c/<name>.h": text, "c/<name>.c": ..., "numpy/<name>.py": ...}`` for every robot file."""
    from .catalog import robot_files
    from .pipeline import generate

    out = {}
    for path in robot_files(robots):
        if progress:
            progress(f"generate {path.name}")
        for folder, target in TARGETS:
            for name, text in generate(path, target).items():
                out[f"{folder}/{name}"] = text
    return out


def regenerate(out="generated", robots=None, progress=None) -> list[str]:
    """Write the expected files under ``out`` and remove the stale ones eomgen wrote there before (files it did
    not write are never touched: :mod:`eomgen.writer`); returns the relative paths changed."""
    from .writer import OutputDirectory

    files = expected_files(robots, progress)
    target = OutputDirectory(out)
    changed = [rel for rel, text in sorted(files.items())
               if not (target.path / rel).is_file() or (target.path / rel).read_bytes() != text.encode("utf-8")]
    target.write({rel: files[rel] for rel in changed})
    stale = [rel for folder, _ in TARGETS for rel in target.owned(f"{folder}/") if rel not in files]
    return changed + target.remove(stale)
