"""What every target shares: the :class:`Target` interface, option dataclasses that declare their CLI flags,
the strict Jinja environment over a target's template folder, and the preamble facts of a module.

A target turns an :class:`~eomgen.ir.module.Module` into ``{file name: text}`` and writes nothing, so emission
is pure and byte-for-byte deterministic. Its options are a frozen dataclass derived from
:class:`TargetOptions`; each field made with :func:`option` is also a flag of ``eomgen generate``.
"""

from __future__ import annotations

import dataclasses
import types
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import jinja2

from ..errors import EomgenError
from ..ir.module import Module


def option(default, *, help: str, choices=None, metavar=None):
    """A target option: a dataclass field with its ``eomgen generate`` flag (``--<name with dashes>``)."""
    return dataclasses.field(default=default, metadata={"help": help, "choices": choices, "metavar": metavar})


@dataclass(frozen=True)
class Flag:
    """One command-line flag of a target option."""

    field: str
    flag: str
    default: object
    help: str
    choices: tuple | None
    metavar: str | None
    kind: type


@dataclass(frozen=True)
class TargetOptions:
    """Base of every target's options (a target without options uses it as is)."""

    @classmethod
    def flags(cls) -> list[Flag]:
        out = []
        for f in dataclasses.fields(cls):
            if "help" not in f.metadata:
                continue
            kind = type(f.default)
            out.append(Flag(f.name, "--" + f.name.replace("_", "-"), f.default, f.metadata["help"],
                            tuple(f.metadata["choices"]) if f.metadata["choices"] else None, f.metadata["metavar"], kind))
        return out

    @classmethod
    def build(cls, target: str, values: dict) -> "TargetOptions":
        """Options from ``{field: value}``: unknown names and values outside the choices are clear errors."""
        known = {f.field: f for f in cls.flags()}
        unknown = sorted(set(values) - set(known))
        if unknown:
            allowed = ", ".join(sorted(known)) or "none"
            raise EomgenError(f"target {target!r} has no option {', '.join(unknown)} (its options: {allowed})")
        for name, value in values.items():
            choices = known[name].choices
            if choices and value not in choices:
                raise EomgenError(f"{known[name].flag}: expected one of {', '.join(map(str, choices))}, got {value!r}")
        return cls(**values)


class Target:
    """An emitter: ``files(module, options)`` → ``{file name: text}``.

    ``name`` is the ``--target`` value, ``options`` the :class:`TargetOptions` subclass of its options and
    ``templates`` the folder of its Jinja templates (built-in targets: ``templates/<name>/``).
    """

    name = ""
    options = TargetOptions
    summary = ""
    """One line for ``eomgen generate --help``: what it writes."""

    @property
    def templates(self) -> Path:
        return template_dir() / self.name

    def files(self, module: Module, options: TargetOptions) -> dict[str, str]:
        raise NotImplementedError

    def render(self, template: str, **context) -> str:
        return environment(self.templates).get_template(template).render(**context)


def template_dir() -> Path:
    """The folder of the built-in targets' templates (``templates/`` at the top level, shipped as package data).

    In a source tree (``pyproject.toml`` next to ``eomgen/`` and ``templates/``) it is that tree's own
    ``templates/``, so code and templates come from the same copy even when the code is imported through
    ``PYTHONPATH`` while another checkout is installed in editable mode (whose finder would map
    ``eomgen.templates`` to the other copy)."""
    tree = Path(__file__).resolve().parents[2]
    if (tree / "pyproject.toml").is_file() and (tree / "templates" / "__init__.py").is_file():
        return tree / "templates"
    return Path(str(resources.files("eomgen.templates")))


_ENVIRONMENTS: dict[Path, jinja2.Environment] = {}


def environment(folder: Path) -> jinja2.Environment:
    """The strict Jinja environment of one template folder (undefined names are errors, no autoescaping)."""
    folder = Path(folder)
    if folder not in _ENVIRONMENTS:
        _ENVIRONMENTS[folder] = jinja2.Environment(
            loader=jinja2.FileSystemLoader(str(folder)),
            undefined=jinja2.StrictUndefined,
            trim_blocks=True,
            lstrip_blocks=True,
            keep_trailing_newline=True,
            autoescape=False,
        )
    return _ENVIRONMENTS[folder]


def common_context(module: Module) -> dict:
    """Facts every template stamps into its preamble (no host paths: only the source file's base name)."""
    return {
        "version": module.provenance.version,
        "robot": module.name,
        "source": module.provenance.source,
        "source_hash": module.provenance.source_hash,
        "dof": module.dof,
        "parameters": [(p.name, repr(float(p.default))) for p in module.parameters],
        "routines": list(module.routines),
    }


def load_module(text: str, name: str):
    """Import generated Python source as a module object without touching the file system."""
    module = types.ModuleType(name)
    exec(compile(text, f"<eomgen:{name}>", "exec"), module.__dict__)
    return module
