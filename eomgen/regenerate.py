"""Rebuild the checked-in ``generated/`` tree: C (double) and NumPy code of every robot in ``robots/`` (YAML and URDF).

``expected_files(robots)`` is pure ({relative path: text}); ``regenerate(out, robots)`` writes it and removes
stale files under ``out/c`` and ``out/numpy``. Run ``eomgen regenerate generated`` from the repository root; ``tests/test_generated_fresh.py`` fails when the
checked-in files differ from what this produces.
"""

from __future__ import annotations

from pathlib import Path

# (sub-directory, target) pairs written for each robot, with default options (symbolic parameters kept, double).
TARGETS = (("c", "c"), ("numpy", "numpy"))


ROBOT_SUFFIXES = (".yaml", ".urdf")


def robot_files(robots) -> list[Path]:
    """Every robot description in ``robots`` (DH YAML and URDF), sorted by name."""
    return sorted(p for p in Path(robots).iterdir() if p.suffix in ROBOT_SUFFIXES)


def expected_files(robots="robots", progress=None) -> dict[str, str]:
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


def regenerate(out="generated", robots="robots", progress=None) -> list[str]:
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
