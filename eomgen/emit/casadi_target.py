"""CasADi emitter: ``<name>_casadi.py`` (SX functions, needs only casadi) and one ``.casadi`` file per function.

The module's Python statements are printed by :class:`CasadiPrinter`, which implements the operation
interface of :class:`eomgen.casadi_api.Lowerer` with strings; the in-process API implements it with SX. Both
therefore build the very same graph, and the ``<name>_<function>.casadi`` files (``Function.save``) are that
graph serialized. CasADi's file serialization is byte-stable across runs for a given CasADi version.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from ..ir import Routine
from ..robot.model import RobotModel
from .base import Options, Target, common_context, register, render

ATOM, POW, UNARY, MUL, ADD = 100, 90, 80, 70, 60


class CasadiPrinter:
    """Strings of Python/CasADi code, one node per operation, parenthesised by precedence (not by habit).

    Each value is ``(text, precedence)``; the printed tree is the operation tree exactly (``-(a*b)`` stays
    a negation of a product), so evaluating the text on SX repeats the :class:`SXOps` calls one to one.
    """

    module = "_ca"

    def __init__(self):
        self.statements: list[tuple[str, str]] = []
        self._shared = 0

    def bind(self, a):
        name = f"_s{self._shared}"
        self._shared += 1
        self.statements.append((name, a[0]))
        return (name, ATOM)

    def assign(self, sym, a):
        self.statements.append((str(sym), a[0]))
        return (str(sym), ATOM)

    @staticmethod
    def _wrap(v, prec):
        text, p = v
        return f"({text})" if p < prec else text

    def const(self, x):
        text = repr(float(x))
        return (text, UNARY if text.startswith("-") else ATOM)

    def add(self, a, b):
        return (f"{self._wrap(a, ADD)} + {self._wrap(b, ADD + 1)}", ADD)

    def sub(self, a, b):
        return (f"{self._wrap(a, ADD)} - {self._wrap(b, ADD + 1)}", ADD)

    def neg(self, a):
        return (f"-{self._wrap(a, UNARY)}", UNARY)

    def mul(self, a, b):
        return (f"{self._wrap(a, MUL)}*{self._wrap(b, MUL + 1)}", MUL)

    def div(self, a, b):
        return (f"{self._wrap(a, MUL)}/{self._wrap(b, MUL + 1)}", MUL)

    def pow(self, a, k):
        return (f"{self._wrap(a, POW + 1)}**{int(k)}", POW)

    def powf(self, a, b):
        return (f"{self._wrap(a, POW + 1)}**{self._wrap(b, POW + 1)}", POW)

    def sqrt(self, a):
        return (f"{self.module}.sqrt({a[0]})", ATOM)

    def call(self, name, a):
        return (f"{self.module}.{name}({a[0]})", ATOM)


def routine_context(r: Routine) -> dict:
    from ..casadi_api import lower_routine

    printer = CasadiPrinter()
    env = {s: (str(s), ATOM) for a in r.inputs for s in a.symbols}
    entries = [text for text, _ in lower_routine(r, printer, env)]
    out = r.outputs[0]
    shape = list(out.shape)
    return {
        "name": r.name,
        "doc": r.doc,
        "inputs": [
            {"name": a.name, "size": a.size, "doc": a.doc, "symbols": [str(s) for s in a.symbols]} for a in r.inputs
        ],
        "assignments": printer.statements,
        "output": {
            "name": out.name,
            "shape": shape,
            "rows": shape[0],
            "cols": shape[1] if len(shape) > 1 else 1,
            "entries": entries,
        },
        "ops": str(r.op_count()),
    }


def load_module(text: str, name: str):
    """Import generated CasADi source as a module object without touching the file system."""
    import types

    module = types.ModuleType(name)
    exec(compile(text, f"<eomgen:{name}>", "exec"), module.__dict__)
    return module


def saved_text(function) -> str:
    """What ``function.save(path)`` writes, as text (the format is ASCII; nothing of the path is stored)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "f.casadi"
        function.save(str(path))
        data = path.read_bytes()
    return data.decode("ascii")


class CasadiTarget(Target):
    name = "casadi"

    def files(self, model: RobotModel, routines: list[Routine], options: Options) -> dict[str, str]:
        from ..casadi_api import routine_function

        ctx = common_context(model, routines)
        ctx["functions"] = [routine_context(r) for r in routines]
        out = {f"{model.name}_casadi.py": render("casadi/module.py.j2", **ctx)}
        for r in routines:
            out[f"{model.name}_{r.name}.casadi"] = saved_text(routine_function(r))
        return out


register(CasadiTarget())
