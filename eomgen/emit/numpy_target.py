"""NumPy emitter: a module of vectorised functions (any leading batch shape, no Python loop over states).

Every routine is printed twice from the same straight line of assignments: for one state (inputs of shape
(n,), or any leading shape of size 1) as the readable expressions themselves, on NumPy scalars; for a batch
as the kernel of :mod:`.numpy_kernel` (one ufunc call per operation into a reused workspace row).
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..ir import Routine
from ..robot.model import RobotModel
from .base import Options, Target, common_context, register, render
from .numpy_kernel import Kernel, element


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


# ------------------------------------------------------------------ template context
def routine_context(r: Routine, printer: NumPyPrinter) -> dict:
    out = r.outputs[0]
    entries = []
    for k, e in enumerate(out.exprs):
        if e != 0:
            entries.append((element(k, out.shape), printer.doprint(e)))
    kernel = Kernel(r)
    return {
        "name": r.name,
        "doc": r.doc,
        "inputs": [
            {"name": a.name, "size": a.size, "doc": a.doc, "symbols": [str(s) for s in a.symbols]} for a in r.inputs
        ],
        "assignments": [(str(s), printer.doprint(e)) for s, e in r.assignments],
        "output": {"name": out.name, "shape": list(out.shape), "entries": entries, "dense": len(entries) == len(out.exprs),
                   "axes": "0, -1" if len(out.shape) == 1 else "(0, 1), (-2, -1)"},
        "ops": str(r.op_count()),
        "rows": kernel.size,
        "row_names": _row_names(kernel.size),
        "kernel": kernel.lines(r.inputs),
    }


def _row_names(k, per_line=12) -> list[str]:
    """``(w0, w1, ...) = _w`` over several lines."""
    names = [f"w{i}," for i in range(k)]
    chunks = [" ".join(names[i : i + per_line]) for i in range(0, k, per_line)]
    chunks[0] = "(" + chunks[0]
    chunks[1:] = [" " + c for c in chunks[1:]]
    chunks[-1] += ") = _w"
    return chunks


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
