"""Numbers and arithmetic printed explicitly, shared by the printers of C and Octave.

Every number is a literal of the target's real type (the printer's ``literal(value)``: integers, rationals,
floats and pi alike); integer powers become parenthesised products, negative powers one division,
``x**(1/2)`` a square root; a product gathers its negative powers into one denominator. A printer mixes
:class:`ExplicitArithmetic` in front of its sympy base printer and sets ``MUL``/``DIV`` (``*``/``/`` in C,
``.*``/``./`` elementwise in Octave) and the hooks ``literal(value)``, ``one()``, ``_func(name, *args)`` and
``general_power(base, exponent)``.
"""

from __future__ import annotations

import math

import sympy as sp
from sympy.printing.precedence import PRECEDENCE


class NoUnevaluated:
    """Skips sympy's per-``doprint`` rewrite of ``re(...)`` around ``UnevaluatedExpr`` (a rebuild of the whole
    expression each time) when the expression has no ``re`` at all, as the intermediate form never does."""

    def _handle_UnevaluatedExpr(self, expr):
        return super()._handle_UnevaluatedExpr(expr) if expr.has(sp.re) else expr


class ExplicitArithmetic(NoUnevaluated):
    MUL = "*"
    DIV = "/"

    def literal(self, value: float) -> str:
        raise NotImplementedError

    def one(self) -> str:
        raise NotImplementedError

    # numbers
    def _print_Integer(self, expr):
        return self.literal(float(int(expr)))

    _print_One = _print_Zero = _print_NegativeOne = _print_Integer

    def _print_Rational(self, expr):
        return self.literal(int(expr.p) / int(expr.q))  # int true division is correctly rounded

    _print_Half = _print_Rational

    def _print_Float(self, expr):
        return self.literal(float(expr))

    def _print_Pi(self, expr):
        return self.literal(math.pi)

    # arithmetic

    def general_power(self, base, exponent) -> str:
        raise NotImplementedError

    def _power(self, base, k: int) -> str:
        """``base**k`` for an integer k >= 1 as a parenthesised product."""
        if k == 1:
            return self.parenthesize(base, PRECEDENCE["Mul"])
        b = self.parenthesize(base, PRECEDENCE["Pow"], strict=True)
        return "(" + self.MUL.join([b] * k) + ")"

    def _denominator(self, base, k: int) -> str:
        return self._power(base, k) if k > 1 else self.parenthesize(base, PRECEDENCE["Pow"], strict=True)

    def _print_Pow(self, expr, rational=False):
        base, ex = expr.args
        if ex == sp.S.Half:
            return self._func("sqrt", base)
        if ex == -sp.S.Half:
            return f"({self.one()}{self.DIV}{self._func('sqrt', base)})"
        if ex.is_Integer and ex > 0:
            return self._power(base, int(ex))
        if ex.is_Integer and ex < 0:
            return f"({self.one()}{self.DIV}{self._denominator(base, -int(ex))})"
        return self.general_power(base, ex)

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
        text = self.MUL.join(parts) if parts else self.one()
        if den:
            if len(den) == 1:
                d = self._denominator(*den[0])
            else:
                d = "(" + self.MUL.join(self._power(b, k) if k > 1 else self.parenthesize(b, PRECEDENCE["Mul"])
                                        for b, k in den) + ")"
            text = f"{text}{self.DIV}{d}"
        return sign + text
