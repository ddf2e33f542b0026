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
    """``{"c/<name>.h": text, "c/<name>.c": ..., "numpy/<name>.py": ...}`` for every robot file."""
    from .pipeline import generate

    out = {}
    for path in robot_files(robots):
        if progress:
            progress(f"generate {path.name}")
        for folder, target in TARGETS:
            for name, text in generate(path, target).items():
                out[f"{folder}/{name}"] = text
    return out


def regenerate(out="generated", robots="robots", progress=None) -> list[str]:
    """Write the expected files under ``out`` and delete stale ones; returns the relative paths changed."""
    out = Path(out)
    files = expected_files(robots, progress)
    changed = []
    for rel, text in sorted(files.items()):
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8", newline="\n")
            changed.append(rel)
    for folder, _ in TARGETS:
        for path in sorted((out / folder).glob("*")):
            rel = path.relative_to(out).as_posix()
            if path.is_file() and rel not in files:
                path.unlink()
                changed.append(rel)
    return changed
