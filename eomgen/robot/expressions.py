"""Whitelisted parser for the number fields of robot files.

Expressions in a robot file are data, never code: the text is parsed with :mod:`ast` and only numbers,
parameter names, ``pi``, ``+ - * / **``, parentheses and ``sqrt``/``sin``/``cos`` calls are turned into
SymPy objects. Nothing is ever passed to ``eval`` or ``sympify``.
"""

from __future__ import annotations

import ast
import math
from typing import Mapping

import sympy as sp

from ..errors import ExpressionError

_FUNCTIONS = {"sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos}
_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}
_UNARY = {ast.USub: lambda a: -a, ast.UAdd: lambda a: a}
ALLOWED = "numbers, parameter names, pi, + - * / **, parentheses and sqrt/sin/cos"


def number(value: float | int) -> sp.Expr:
    """An exact SymPy number for a YAML number (0.3 becomes 3/10, so cancellations stay exact)."""
    if isinstance(value, bool):
        raise ExpressionError(f"expected a number, got the boolean {value!r}")
    if isinstance(value, int):
        return sp.Integer(value)
    if not math.isfinite(value):
        raise ExpressionError(f"expected a finite number, got {value!r}")
    return sp.Rational(repr(value))


def parse_expression(value, symbols: Mapping[str, sp.Symbol]) -> sp.Expr:
    """Turn a YAML scalar (number or expression string) into a SymPy expression.

    ``symbols`` maps the parameter names that may appear to their SymPy symbols.
    Raises :class:`ExpressionError` with a short reason on anything outside the grammar.
    """
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return number(value)
    if not isinstance(value, str):
        raise ExpressionError(f"expected a number or an expression string, got {type(value).__name__} {value!r}")
    text = value.strip()
    if not text:
        raise ExpressionError("expected a number or an expression, got an empty string")
    if len(text) > 1000:
        raise ExpressionError("expression longer than 1000 characters")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        raise ExpressionError(f"cannot parse {text!r}: allowed are {ALLOWED}") from None
    return _convert(tree.body, symbols, text)


def _convert(node, symbols, text):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return number(node.value)
    if isinstance(node, ast.Name):
        if node.id == "pi":
            return sp.pi
        if node.id in symbols:
            return symbols[node.id]
        known = ", ".join(sorted(symbols)) or "none"
        raise ExpressionError(f"unknown name {node.id!r} in {text!r} (parameters defined: {known})")
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left = _convert(node.left, symbols, text)
        right = _convert(node.right, symbols, text)
        if isinstance(node.op, ast.Div) and right == 0:
            raise ExpressionError(f"division by zero in {text!r}")
        return _BINARY[type(node.op)](left, right)
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_convert(node.operand, symbols, text))
    if (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id in _FUNCTIONS
        and len(node.args) == 1
        and not node.keywords
    ):
        return _FUNCTIONS[node.func.id](_convert(node.args[0], symbols, text))
    raise ExpressionError(f"{text!r} is not an allowed expression: allowed are {ALLOWED}")
