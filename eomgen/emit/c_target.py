"""C emitter: one ``<name>.h`` + ``<name>.c`` pair of C99 functions for firmware (double or float).

Straight-line bodies only: no heap, no recursion, no static state, nothing beyond ``<math.h>``. Every number
is printed as a literal of the chosen real type (``9.81`` / ``9.81f``), integer powers become products and
``--real float`` uses ``sinf``/``cosf``/``sqrtf``, so the code compiles warning-free under
``-Wconversion -Wdouble-promotion`` in both precisions, as C99 and as C++.
"""

from __future__ import annotations


import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

from ..errors import EomgenError
from ..ir import Routine
from ..robot.model import RobotModel
from .base import Options, Target, common_context, register, render

REALS = ("double", "float")
TRIGS = ("poly", "libm")

# Layout and unit notes per argument name, stamped into the header comments.
LAYOUTS = {
    "q": "q[i] joint i+1 position [rad | m]",
    "qd": "qd[i] joint i+1 velocity [rad/s | m/s]",
    "qdd": "qdd[i] joint i+1 acceleration [rad/s^2 | m/s^2]",
    "tau": "tau[i] joint i+1 torque/force [N m | N]",
    "p": "p[k] robot parameter k, order and defaults as listed at the top of this header",
    "M": "M[N*i + j] = M_ij, row-major N x N [kg m^2 | kg m | kg]",
    "C": "C[N*i + j] = C_ij, row-major N x N (Christoffel; C qd = Coriolis/centrifugal torques) [N m s]",
    "g": "g[i] gravity torque/force of joint i+1 [N m | N]",
    "T": "T[4*r + c], row-major 4 x 4 homogeneous base -> end-effector transform [m]",
    "J": "J[N*r + c], row-major 6 x N; rows 0-2 linear [m/s], rows 3-5 angular [rad/s] velocity, base axes",
    "MCg": "MCg[N*r + c], row-major (2N+1) x N: rows 0..N-1 M, rows N..2N-1 C (Christoffel), row 2N g",
}
LAYOUTS["tau_out"] = "tau[i] joint i+1 torque/force [N m | N]"
LAYOUTS["qdd_out"] = "qdd[i] joint i+1 acceleration [rad/s^2 | m/s^2]"


class CPrinter(C99CodePrinter):
    """C99 expressions in ``double`` or ``float``: typed literals, products for integer powers, ``*f`` math.

    ``names`` maps symbols to the C identifier to print (parameters become ``p_<name>`` locals).
    """

    _FUNCS = {"sin": "sin", "cos": "cos", "tan": "tan", "tanh": "tanh", "Abs": "fabs"}

    def __init__(self, real: str = "double", names=None):
        if real not in REALS:
            raise EomgenError(f"--real: expected one of {', '.join(REALS)}, got {real!r}")
        super().__init__({"strict": False})
        self.real = real
        self.suffix = "f" if real == "float" else ""
        self.names = dict(names or {})

    # ------------------------------------------------------------------ numbers
    def literal(self, value: float) -> str:
        """Shortest literal that reads back to ``value`` in the target type, with its suffix."""
        if not np.isfinite(value):
            raise EomgenError(f"the C emitter cannot print the non-finite constant {value!r}")
        text = str(np.float32(value)) if self.real == "float" else repr(float(value))
        if "." not in text and "e" not in text:
            text += ".0"
        return text + self.suffix

    def _print_Integer(self, expr):
        return self.literal(float(int(expr)))

    _print_One = _print_Zero = _print_NegativeOne = _print_Integer

    def _print_Rational(self, expr):
        return self.literal(int(expr.p) / int(expr.q))  # int true division is correctly rounded

    _print_Half = _print_Rational

    def _print_Float(self, expr):
        return self.literal(float(expr))

    def _print_Pi(self, expr):
        return self.literal(float(sp.pi.evalf(20)))

    # ------------------------------------------------------------------ symbols and functions
    def _print_Symbol(self, expr):
        return self.names.get(expr, expr.name)

    def _func(self, name, *args):
        return f"{name}{self.suffix}({', '.join(self._print(a) for a in args)})"

    def _print_Function(self, expr):
        name = type(expr).__name__
        if name in self._FUNCS:
            return self._func(self._FUNCS[name], *expr.args)
        raise EomgenError(f"the C emitter cannot print function {name}")

    _print_sin = _print_cos = _print_tan = _print_tanh = _print_Abs = _print_Function

    def _print_sign(self, expr):
        """sign(x) in the real type (a bare comparison would be an int and trip -Wconversion)."""
        x = self._print(expr.args[0])
        zero, one = self.literal(0.0), self.literal(1.0)
        return f"(({x}) > {zero} ? {one} : (({x}) < {zero} ? -{one} : {zero}))"

    # ------------------------------------------------------------------ arithmetic
    def _power(self, base, k: int) -> str:
        """``base**k`` for an integer k >= 1 as a parenthesised product."""
        if k == 1:
            return self.parenthesize(base, PRECEDENCE["Mul"])
        b = self.parenthesize(base, PRECEDENCE["Pow"], strict=True)
        return "(" + "*".join([b] * k) + ")"

    def _print_Pow(self, expr, rational=False):
        base, ex = expr.args
        if ex == sp.S.Half:
            return self._func("sqrt", base)
        if ex == -sp.S.Half:
            return f"({self.literal(1.0)}/{self._func('sqrt', base)})"
        if ex.is_Integer and ex > 0:
            return self._power(base, int(ex))
        if ex.is_Integer and ex < 0:
            k = -int(ex)
            den = self._power(base, k) if k > 1 else self.parenthesize(base, PRECEDENCE["Pow"], strict=True)
            return f"({self.literal(1.0)}/{den})"
        return self._func("pow", base, ex)

    def _print_Mul(self, expr):
        coeff, rest = expr.as_coeff_Mul()
        sign = ""
        if coeff < 0:
            sign, coeff = "-", -coeff
        num, den = [], []
        for f in (rest.as_ordered_factors() if rest != 1 else []):
            if f.is_Pow and f.exp.is_Integer and f.exp < 0:
                den.append((f.base, -int(f.exp)))
            else:
                num.append(f)
        parts = [] if coeff == 1 else [self._print(coeff)]
        parts += [self.parenthesize(f, PRECEDENCE["Mul"]) for f in num]
        text = "*".join(parts) if parts else self.literal(1.0)
        if den:
            if len(den) == 1:
                b, k = den[0]
                d = self._power(b, k) if k > 1 else self.parenthesize(b, PRECEDENCE["Pow"], strict=True)
            else:
                d = "(" + "*".join(self._power(b, k) if k > 1 else self.parenthesize(b, PRECEDENCE["Mul"]) for b, k in den) + ")"
            text = f"{text}/{d}"
        return sign + text


# ---------------------------------------------------------------------------------- context building
def macro_prefix(model: RobotModel) -> str:
    return model.name.upper()


def _bound(name: str, prefix: str) -> str:
    """Array bound of an argument in the header's macros (``N``, ``N*N``, ``6*N``, ``16``)."""
    n = f"{prefix}_DOF"
    return {
        "q": n, "qd": n, "qdd": n, "tau": n, "p": f"{prefix}_NP",
        "M": f"{n}*{n}", "C": f"{n}*{n}", "g": n, "qdd_out": n, "tau_out": n, "T": "16", "J": f"6*{n}",
        "MCg": f"(2*{n}+1)*{n}",
    }[name]


def trig_arguments(r: Routine) -> list:
    """Distinct arguments of the sin/cos in ``r`` that depend on the inputs only, in order of first use."""
    inputs = {s for a in r.inputs for s in a.symbols}
    args, seen = [], set()
    for e in [rhs for _, rhs in r.assignments] + list(r.outputs[0].exprs):
        for f in sorted(sp.sympify(e).atoms(sp.sin, sp.cos), key=sp.default_sort_key):
            x = f.args[0]
            if x not in seen and x.free_symbols <= inputs:
                seen.add(x)
                args.append(x)
    return args


def _batched_trig(r: Routine, printer: CPrinter):
    """(printer, arguments, substitution) that read sin/cos from the ``trig_sin``/``trig_cos`` arrays."""
    args = trig_arguments(r)
    if not args:
        return printer, [], {}
    names = dict(printer.names)
    subs = {}
    for k, x in enumerate(args):
        s, c = sp.Symbol(f"_trig_sin{k}", real=True), sp.Symbol(f"_trig_cos{k}", real=True)
        names[s], names[c] = f"trig_sin[{k}]", f"trig_cos[{k}]"
        subs[sp.sin(x)], subs[sp.cos(x)] = s, c
    return CPrinter(printer.real, names), [printer.doprint(x) for x in args], subs


def routine_context(r: Routine, model: RobotModel, printer: CPrinter, prefix: str, trig: str = "poly") -> dict:
    out = r.outputs[0]
    used = set()
    for _, rhs in r.assignments:
        used |= rhs.free_symbols
    for e in out.exprs:
        used |= sp.sympify(e).free_symbols
    real = printer.real
    inputs, unpack, unused = [], [], []
    for a in r.inputs:
        inputs.append({"decl": f"const {real} {a.name}[{_bound(a.name, prefix)}]", "name": a.name, "layout": LAYOUTS[a.name]})
        loads = [(printer.doprint(s), f"{a.name}[{k}]") for k, s in enumerate(a.symbols) if s in used]
        if loads:
            unpack.extend(loads)
        else:
            unused.append(a.name)
    trig_args, subs = [], {}
    if trig == "poly":
        printer, trig_args, subs = _batched_trig(r, printer)
    key = f"{out.name}_out" if out.name in ("tau", "qdd") else out.name
    output = {
        "decl": f"{real} {out.name}[{_bound(key, prefix)}]",
        "name": out.name,
        "layout": LAYOUTS[key],
        "entries": [(k, printer.doprint(sp.sympify(e).xreplace(subs))) for k, e in enumerate(out.exprs)],
    }
    return {
        "name": r.name,
        "cname": f"{model.name}_{r.name}",
        "doc": r.doc,
        "inputs": inputs,
        "output": output,
        "signature": ", ".join([a["decl"] for a in inputs] + [output["decl"]]),
        "unused": unused,
        "unpack": unpack,
        "trig": trig_args,
        "assignments": [(printer.doprint(s), printer.doprint(e.xreplace(subs))) for s, e in r.assignments],
        "ops": str(r.op_count()),
        "temps": len(r.assignments),
    }


def context(model: RobotModel, routines: list[Routine], options: Options) -> dict:
    if options.trig not in TRIGS:
        raise EomgenError(f"--trig: expected one of {', '.join(TRIGS)}, got {options.trig!r}")
    prefix = macro_prefix(model)
    names = {p.symbol: f"p_{p.name}" for p in model.parameters}
    printer = CPrinter(options.real, names)
    functions = [routine_context(r, model, printer, prefix, options.trig) for r in routines]
    ctx = common_context(model, routines)
    ctx.update(
        real=options.real,
        prefix=prefix,
        guard=f"EOMGEN_{prefix}_H",
        header=f"{model.name}.h",
        np=len(model.parameters),
        numeric=options.numeric,
        param_list=[
            {"index": k, "name": p.name, "local": names[p.symbol], "default": printer.literal(float(p.default))}
            for k, p in enumerate(model.parameters)
        ],
        functions=functions,
        sincos=f"{model.name}_sincos" if any(f["trig"] for f in functions) else "",
    )
    return ctx


class CTarget(Target):
    name = "c"

    def files(self, model: RobotModel, routines: list[Routine], options: Options) -> dict[str, str]:
        ctx = context(model, routines, options)
        return {
            f"{model.name}.h": render("c/header.h.j2", **ctx),
            f"{model.name}.c": render("c/source.c.j2", **ctx),
        }


register(CTarget())
