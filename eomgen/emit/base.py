"""What every emitter shares: the strict Jinja environment, the target registry and ``generate``.

An emitter is a :class:`Target`: a printer (one expression to one string) plus a context builder; the
templates under ``templates/<target>/`` hold the structure. ``generate`` returns ``{file name: text}`` and
writes nothing, so it is pure and byte-for-byte deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import jinja2

from .. import __version__
from ..ir import Routine, lower_all
from ..robot.model import RobotModel
from ..symbolic import QUANTITIES, derive

TARGETS: dict[str, "Target"] = {}


def register(target: "Target") -> "Target":
    TARGETS[target.name] = target
    return target


def template_dir() -> Path:
    return Path(str(resources.files("eomgen.templates")))


_ENV = None


def environment() -> jinja2.Environment:
    global _ENV
    if _ENV is None:
        _ENV = jinja2.Environment(
            loader=jinja2.FileSystemLoader(str(template_dir())),
            undefined=jinja2.StrictUndefined,
            trim_blocks=True,
            lstrip_blocks=True,
            keep_trailing_newline=True,
            autoescape=False,
        )
    return _ENV


def render(template: str, **context) -> str:
    return environment().get_template(template).render(**context)


@dataclass(frozen=True)
class Options:
    numeric: bool = False
    real: str = "double"
    trig: str = "poly"
    """C target: ``poly`` evaluates each function's sin/cos in one vectorisable polynomial loop (libm beyond
    its range), ``libm`` calls sin/cos of <math.h> for each."""


class Target:
    """An emitter: ``files(model, routines, options)`` → ``{file name: text}``."""

    name = ""

    def files(self, model: RobotModel, routines: list[Routine], options: Options) -> dict[str, str]:
        raise NotImplementedError


def common_context(model: RobotModel, routines: list[Routine]) -> dict:
    """Facts every template stamps into its preamble (no host paths: only the file's base name)."""
    return {
        "version": __version__,
        "robot": model.name,
        "source": Path(model.source).name,
        "source_hash": model.source_hash,
        "dof": model.dof,
        "parameters": [(p.name, repr(float(p.default))) for p in model.parameters],
        "routines": routines,
    }


def prepare(model: RobotModel, numeric: bool = False, progress=None, names=None):
    """Model (parameters baked in when ``numeric``) and its lowered routines."""
    if numeric:
        model = model.numeric()
    derivation = derive(model, progress=progress)
    routines = lower_all(derivation, names or list(QUANTITIES))
    return model, routines


def generate(model: RobotModel, target: str, options: Options = Options(), progress=None) -> dict[str, str]:
    if target not in TARGETS:
        raise KeyError(f"unknown target {target!r}; expected one of {', '.join(sorted(TARGETS))}")
    model, routines = prepare(model, options.numeric, progress)
    if progress:
        progress(f"emit {target}")
    return TARGETS[target].files(model, routines, options)
