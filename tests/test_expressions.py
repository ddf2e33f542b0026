"""The whitelisted expression grammar of robot files."""

import pytest
import sympy as sp

from eomgen.errors import ExpressionError
from eomgen.robot.expressions import parse_expression

a1 = sp.Symbol("a1", real=True)
SYMS = {"a1": a1}


@pytest.mark.parametrize(
    "text, expected",
    [
        (0.3, sp.Rational(3, 10)),
        (2, sp.Integer(2)),
        ("pi/2", sp.pi / 2),
        ("-pi/2", -sp.pi / 2),
        ("a1/2", a1 / 2),
        ("2*a1**2 + (a1 - 1)", 2 * a1**2 + a1 - 1),
        ("sqrt(2)*cos(pi/4)", sp.Integer(1)),
        ("sin(a1)", sp.sin(a1)),
        ("1e-3", sp.Rational(1, 1000)),
    ],
)
def test_allowed(text, expected):
    assert sp.simplify(parse_expression(text, SYMS) - expected) == 0


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('true')",
        "a1.real",
        "[1, 2]",
        "lambda: 1",
        "exp(1)",
        "sin(1, 2)",
        "a1[0]",
        "'text'",
        "a1 if 1 else 2",
        "1 < 2",
        "True",
        "x",
        "",
        "1 +",
        "sqrt(x=1)",
    ],
)
def test_rejected(text):
    with pytest.raises(ExpressionError):
        parse_expression(text, SYMS)


def test_non_string_non_number_rejected():
    for value in (None, [1], {"a": 1}, True):
        with pytest.raises(ExpressionError):
            parse_expression(value, SYMS)


@pytest.mark.parametrize(
    "text, reason",
    [
        ("2**2**2**30", "|exponent| <= 64"),
        ("9**9**9", "|exponent| <= 64"),
        ("2**a1", "exponent of ** must be a number"),
        ("((((9**64)**64)**64)**64)**64", "1e400"),
        ("-" * 999 + "1", "deeper than 50"),
        ("(" * 10000 + "1" + ")" * 10000, "1000 characters"),
        ("1" + "0" * 30, "30 digits"),
        ("sqrt(-1)", "not real"),
        ("1/(cos(1)**2 + sin(1)**2 - 1)", "division by zero"),
        ("0**-1", "division by zero"),
        ("a1*10**31", "1e30"),
        ("1e400", "finite"),
        ("2*10**31*sin(1)", "1e30"),
    ],
)
def test_limits(text, reason):
    with pytest.raises(ExpressionError, match=None) as info:
        parse_expression(text, SYMS)
    assert reason in str(info.value), str(info.value)


def test_numeric_value():
    from eomgen.robot.expressions import numeric_value

    assert numeric_value(parse_expression("sqrt(a1)", SYMS), {a1: sp.Rational(1, 4)}) == 0.5
    for text, value in (("sqrt(a1)", -1), ("1/(a1 - 1)", 1)):
        with pytest.raises(ExpressionError):
            numeric_value(parse_expression(text, SYMS), {a1: value})
