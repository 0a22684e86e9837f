"""The safe expression parser: grammar, evaluation (numpy and codac agree), errors."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

from robtest.errors import RobtestError
from robtest.geometry import expr
from robtest.geometry.expr import ExpressionError, parse_expression, parse_inequality
from robtest.geometry.intervals import codac, restoring_rounding


def value(text: str, x=0.0, y=0.0, z=0.0) -> float:
    return float(parse_expression(text).evaluate({"x": x, "y": y, "z": z}))


@pytest.mark.parametrize(
    "text, x, expected",
    [
        ("-x^2", 3.0, -9.0),  # ^ binds tighter than unary minus
        ("2^3^2", 0.0, 512.0),  # ^ is right associative
        ("x - 1 - 1", 5.0, 3.0),  # - is left associative
        ("x / 2 / 5", 20.0, 2.0),
        ("1 + 2 * x ^ 2", 3.0, 19.0),
        ("(1 + 2) * x", 3.0, 9.0),
        ("x^-1", 4.0, 0.25),
        ("x^(1/2)", 9.0, 3.0),
        ("--x", 2.0, 2.0),
        ("+x", 2.0, 2.0),
        ("1.5e2 + .5 + 2.", 0.0, 152.5),
        ("min(x, 2) + max(x, 2)", 5.0, 7.0),
        ("abs(-x) + sqrt(x^2)", 3.0, 6.0),
        ("cos(pi) + sin(0) + exp(0)", 0.0, 0.0),
        ("(-x)^3", 2.0, -8.0),
    ],
)
def test_grammar_and_precedence(text, x, expected):
    assert value(text, x=x) == pytest.approx(expected, rel=1e-15, abs=1e-15)


def test_undefined_points_evaluate_to_nan_in_numpy():
    x = np.array([-4.0, 0.0, 4.0])
    assert np.isnan(parse_expression("sqrt(x)").evaluate({"x": x})).tolist() == [True, False, False]
    assert np.isnan(parse_expression("1 / x").evaluate({"x": x})).tolist() == [False, True, False]
    assert np.isnan(parse_expression("x^0.5").evaluate({"x": x})).tolist() == [True, False, False]
    # integral powers are defined for negative bases
    assert parse_expression("x^3").evaluate({"x": x}).tolist() == [-64.0, 0.0, 64.0]


def test_inequality_sides_and_holds():
    ineq = parse_inequality("x >= y + 1")
    assert not ineq.strict
    x = np.array([0.0, 2.0, 3.0])
    assert ineq.holds(x, np.ones(3), np.zeros(3)).tolist() == [False, True, True]
    strict = parse_inequality("x > y + 1")
    assert strict.strict
    assert strict.holds(x, np.ones(3), np.zeros(3)).tolist() == [False, False, True]
    # undefined is not in the region
    assert parse_inequality("sqrt(x) <= 10").holds(np.array([-1.0]), 0.0, 0.0).tolist() == [False]


EXPRESSIONS = [
    "(x/300)^2 + (y/200)^2 + ((z-400)/100)^2 - 1",
    "(sqrt(x^2 + y^2) - 300)^2 + z^2",
    "abs(x/250)^4 + abs(y/150)^4 + abs(z/100)^4",
    "sin(x/100) * cos(y/70) + exp(z/1000) - min(x, y) / max(abs(z), 1)",
    "-x^2 + 2^-3 * y - z/(1 + y^2)",
    "x^(3/2) + y^3 - (z - 1)^-2",
]


@pytest.mark.parametrize("text", EXPRESSIONS)
def test_codac_enclosure_contains_numpy_value(text):
    """Two independent evaluations: numpy floats and codac intervals at the same points."""
    node = parse_expression(text)
    rng = np.random.default_rng(7)
    points = rng.uniform(-600, 600, (200, 3))
    numpy_values = node.evaluate({"x": points[:, 0], "y": points[:, 1], "z": points[:, 2]})
    with restoring_rounding():
        v = codac.VectorVar(3)
        f = codac.AnalyticFunction([v], node.to_codac({"x": v[0], "y": v[1], "z": v[2]}))
        enclosures = [f.eval(codac.IntervalVector(codac.Vector(p.tolist()))) for p in points]
    checked = 0
    for p, expected, enclosure in zip(points, np.broadcast_to(numpy_values, len(points)), enclosures):
        if np.isnan(expected):
            assert enclosure.is_empty(), (p, text)
            continue
        slack = 1e-12 * (1 + abs(expected))  # numpy rounds; codac encloses the exact value
        assert enclosure.lb() - slack <= expected <= enclosure.ub() + slack, (p, text)
        checked += 1
    assert checked > 50


@pytest.mark.parametrize(
    "text, column, message",
    [
        ("sqrt(x^2 + y^2 <= 1", 16, "expected '\\)', found '<='"),
        ("(x + 1 <= 2", 8, "expected '\\)'"),
        ("x + 1) <= 2", 6, "unmatched '\\)'"),
        ("x + <= 1", 5, "expected a number, a name or '\\(', found '<='"),
        ("x^2 + y^2", 10, "expected a comparison"),
        ("x <= 1 <= 2", 8, "only one comparison"),
        ("x^2 + w <= 1", 7, "unknown name 'w'"),
        ("x $ 1 <= 2", 3, "unexpected character '\\$'"),
        ("x**2 <= 1", 2, "use|write powers with '\\^'"),
        ("x = 1", 3, "'=' is not allowed"),
        ("x == 1", 3, "'==' is not allowed"),
        ("x =< 1", 3, "write '<='"),
        ("x^y <= 1", 3, "exponent must be a constant"),
        ("sqrt(x, y) <= 1", 1, "sqrt takes 1 argument, got 2"),
        ("min(x) <= 1", 1, "min takes 2 arguments, got 1"),
        ("sqrt x <= 1", 6, "expected '\\(' after sqrt"),
        ("1e999 * x <= 1", 1, "out of range"),
        ("x 2 <= 1", 3, "expected an operator or a comparison, found '2'"),
        ("x <= 1 2", 8, "expected an operator or the end, found '2'"),
        ("1 <= 2", 1, "does not depend on x, y or z"),
        ("   ", 1, "empty"),
        ("x <=", 5, "found the end of the text"),
    ],
)
def test_malformed_inequalities_name_the_column(text, column, message):
    with pytest.raises(ExpressionError, match=message) as info:
        parse_inequality(text)
    assert info.value.column == column
    assert str(info.value).startswith(f"col {column}: ")
    assert isinstance(info.value, RobtestError)


def test_nothing_is_evaluated_as_python():
    with pytest.raises(ExpressionError, match="unknown name '__import__'"):
        parse_inequality("__import__(x) <= 1")
    with pytest.raises(ExpressionError, match="unexpected character"):
        parse_inequality("x.real <= 1")


def test_non_text_is_rejected():
    with pytest.raises(ExpressionError, match="expected the inequality as text, got int"):
        parse_inequality(3)


def test_docstring_examples():
    failures, tried = doctest.testmod(expr, raise_on_error=False)[:2]
    assert tried > 0 and failures == 0


def test_pi_is_math_pi():
    assert value("pi") == math.pi


@pytest.mark.parametrize(
    "text, message",
    [
        ("(" * 150 + "x" + ")" * 150 + " <= 1", "nested more than 100 levels deep"),
        ("-" * 150 + "x <= 1", "nested more than 100 levels deep"),
        ("x" + " + x" * 300 + " <= 1", "longer than 1000 characters"),
    ],
)
def test_pathological_texts_are_refused_not_crashed(text, message):
    with pytest.raises(ExpressionError, match=message):
        parse_inequality(text)


def test_longest_accepted_chain_still_compiles_for_codac():
    from robtest.geometry.implicit import compile_region
    from robtest.scene.model import Implicit

    text = " + ".join(["x"] * 240) + " <= 240"
    assert len(text) <= expr.MAX_LENGTH
    region = compile_region(Implicit((text,)))
    assert region.zone_status([[0.0, 0, 0]], [[2.0, 0, 0]]).tolist() == [1]
    assert region.zone_status([[1.5, 0, 0]], [[2.0, 0, 0]]).tolist() == [0]
