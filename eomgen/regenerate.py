"""Rebuild the checked-in ``generated/`` tree: C (double) and NumPy code of every shipped robot (YAML and URDF),
and, with ``figures``, the drawings of those robots (``docs/figures/robots/<name>.svg`` in the repository).

``expected_files(robots)`` and ``expected_figures(robots)`` are pure ({relative path: text});
``regenerate(out, robots, figures=...)`` writes them and removes stale files under ``out/c``, ``out/numpy`` and
``figures``. ``robots`` is a robot file, a directory or a list of them (:func:`.catalog.robot_files`); default:
the shipped robots of the package ``eomgen.robots``, so ``eomgen regenerate generated`` works from any
directory. ``tests/test_generated_fresh.py`` fails when the checked-in files differ from what this produces.
"""

from __future__ import annotations

from pathlib import Path

from .catalog import robot_files

# (sub-directory, target) pairs written for each robot, with default options (symbolic parameters kept, double).
TARGETS = (("c", "c"), ("numpy", "numpy"))


def expected_files(robots=None, progress=None) -> dict[str, str]:
    """``{"c/<name>.h": text, "c/<name>.c": ..., "numpy/<name>.py": ...}`` for every robot file; the robots are
    generated in parallel over the cores (:func:`eomgen.ir.parallel.ordered_map`), each one's progress line on
    ``progress``; the result does not depend on the order they finish in."""
    from .ir.parallel import ordered_map
    from .pipeline import generate

    paths = robot_files(robots)

    def one(k_path):
        k, path = k_path
        if progress:
            progress(f"generate {path.name} ({k + 1} of {len(paths)})")
        return {f"{folder}/{name}": text for folder, target in TARGETS for name, text in generate(path, target).items()}

    out = {}
    for files in ordered_map(one, list(enumerate(paths)), cost=lambda kp: (kp[1].suffix == ".urdf", kp[1].stat().st_size)):
        out.update(files)
    return out


FIGURES = "docs/figures/robots"
"""Where ``eomgen regenerate`` puts the drawings (relative to the repository root)."""


def expected_figures(robots=None, progress=None) -> dict[str, str]:
    """``{"<name>.svg": text}``: the drawing (``eomgen draw --frames`` at q = 0) of every robot file."""
    from .drawing import drawing_svg
    from .robot import load_robot

    out = {}
    for path in robot_files(robots):
        if progress:
            progress(f"draw {path.name}")
        model = load_robot(path)
        out[f"{model.name}.svg"] = drawing_svg(model, frames=True)
    return out


def _update(out, files: dict, folders) -> list[str]:
    """Write ``files`` that differ under ``out``; remove what eomgen wrote before under ``folders`` and no longer
    produces; the relative paths changed."""
    from .writer import OutputDirectory

    target = OutputDirectory(out)
    changed = [rel for rel, text in sorted(files.items())
               if not (target.path / rel).is_file() or (target.path / rel).read_bytes() != text.encode("utf-8")]
    target.write({rel: files[rel] for rel in changed})
    stale = [rel for folder in folders for rel in target.owned(folder) if rel not in files]
    return changed + target.remove(stale)


def regenerate(out="generated", robots=None, progress=None, figures=None) -> list[Path]:
    """Write the expected files under ``out`` (and, with ``figures``, the drawings there) and remove the stale ones
    eomgen wrote there before (files it did not write are never touched: :mod:`eomgen.writer`); returns the paths
    changed (``out/...``, ``figures/...``)."""
    changed = [Path(out) / rel for rel in _update(out, expected_files(robots, progress), [f"{folder}/" for folder, _ in TARGETS])]
    if figures is not None:
        changed += [Path(figures) / rel for rel in _update(figures, expected_figures(robots, progress), [""])]
    return changed
