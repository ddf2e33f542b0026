"""NumPy emitter: a module of vectorised functions (any leading batch shape, no Python loop over states)."""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..ir import Routine
from ..robot.model import RobotModel
from .base import Options, Target, common_context, register, render


class NumPyPrinter(PythonCodePrinter):
    """Elementwise NumPy expressions: ``np.sin``, ``np.sqrt``; integer powers as ``x**k``."""

    _FUNCS = {"sin": "np.sin", "cos": "np.cos", "tan": "np.tan", "tanh": "np.tanh", "sign": "np.sign", "Abs": "np.abs"}

    def _print_Function(self, expr):
        name = type(expr).__name__
        if name in self._FUNCS:
            return f"{self._FUNCS[name]}({', '.join(self._print(a) for a in expr.args)})"
        raise ValueError(f"the NumPy emitter cannot print function {name}")

    _print_sin = _print_cos = _print_tan = _print_tanh = _print_sign = _print_Abs = _print_Function

    def _print_Pow(self, expr, rational=False):
        base, ex = expr.args
        b = self.parenthesize(base, 100)
        if ex == sp.S.Half:
            return f"np.sqrt({self._print(base)})"
        if ex == -sp.S.Half:
            return f"(1/np.sqrt({self._print(base)}))"
        if ex == -1:
            return f"(1/{b})"
        if ex.is_Integer and ex < 0:
            return f"(1/{b}**{-int(ex)})"
        if ex.is_Integer:
            return f"{b}**{int(ex)}"
        return f"{b}**({self._print(ex)})"

    def _print_Rational(self, expr):
        return f"{expr.p}/{expr.q}"

    def _print_Float(self, expr):
        return repr(float(expr))


def routine_context(r: Routine, printer: NumPyPrinter) -> dict:
    out = r.outputs[0]
    entries = []
    for k, e in enumerate(out.exprs):
        if e != 0:
            idx = ", ".join(str(i) for i in _unravel(k, out.shape))
            entries.append((idx, printer.doprint(e)))
    return {
        "name": r.name,
        "doc": r.doc,
        "inputs": [
            {"name": a.name, "size": a.size, "doc": a.doc, "symbols": [str(s) for s in a.symbols]} for a in r.inputs
        ],
        "assignments": [(str(s), printer.doprint(e), dead) for (s, e), dead in zip(r.assignments, last_uses(r))],
        "output": {"name": out.name, "shape": list(out.shape), "entries": entries},
        "ops": str(r.op_count()),
    }


def last_uses(r: Routine) -> list[list[str]]:
    """Per assignment, the temporaries it uses for the last time (freed right after, so the working set of a
    large batch stays small and warm in cache). Temporaries the output reads are kept."""
    temps = {s for s, _ in r.assignments}
    kept = set()
    for e in r.outputs[0].exprs:
        kept |= sp.sympify(e).free_symbols
    seen = set(kept)
    out = []
    for _, rhs in reversed(r.assignments):
        fresh = sorted((rhs.free_symbols & temps) - seen, key=lambda x: int(x.name[1:]))
        seen |= set(fresh)
        out.append([x.name for x in fresh])
    return out[::-1]


def _unravel(k, shape):
    if len(shape) == 1:
        return (k,)
    return (k // shape[1], k % shape[1])


def load_module(text: str, name: str):
    """Import generated NumPy source as a module object without touching the file system."""
    import types

    module = types.ModuleType(name)
    exec(compile(text, f"<eomgen:{name}>", "exec"), module.__dict__)
    return module


def numpy_module(model: RobotModel, method: str = "newton_euler", numeric: bool = False, names=None, progress=None):
    """The generated NumPy code of ``model`` (derived by ``method``; only ``names`` if given) as a module object."""
    from ..ir import lower_all
    from ..symbolic import derive

    model_used = model.numeric() if numeric else model
    routines = lower_all(derive(model_used, method, progress=progress), names)
    (text,) = NumPyTarget().files(model_used, routines, Options(numeric=numeric)).values()
    return load_module(text, f"{model.name}_{method}")


class NumPyTarget(Target):
    name = "numpy"

    def files(self, model: RobotModel, routines: list[Routine], options: Options) -> dict[str, str]:
        printer = NumPyPrinter({"fully_qualified_modules": False})
        ctx = common_context(model, routines)
        ctx["functions"] = [routine_context(r, printer) for r in routines]
        return {f"{model.name}.py": render("numpy/module.py.j2", **ctx)}


register(NumPyTarget())
