"""Writing generated files: the one place where eomgen puts output on disk."""

from __future__ import annotations

from pathlib import Path

from .errors import EomgenError


def write_files(out, files: dict[str, str], progress=None) -> list[Path]:
    """Write ``{file name: text}`` into the directory ``out`` (created if missing); returns the paths."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise EomgenError(f"{out}: --out must be a directory, and this is a file")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in sorted(files.items()):
        path = out / name
        path.write_text(text, encoding="utf-8", newline="\n")
        paths.append(path)
        if progress:
            progress(f"wrote {path}")
    return paths
