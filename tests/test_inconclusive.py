"""Comparisons of intervals never return a quiet bool (ANCHORS point 4)."""

from __future__ import annotations

import operator

import numpy as np
import pytest

from ampt_cli import interval as iv
from ampt_cli.interval import InconclusiveError, Interval

CASES = {
    "overlapping": (Interval(0.0, 2.0), Interval(1.0, 3.0)),
    "disjoint": (Interval(0.0, 1.0), Interval(2.0, 3.0)),
    "equal points": (Interval(1.0), Interval(1.0)),
    "batch": (Interval(np.zeros(3), np.ones(3)), Interval(np.ones(3), 2 * np.ones(3))),
    "empty": (iv.empty(), iv.empty()),
    "with float": (Interval(0.0, 2.0), 1.0),
}
OPS = [operator.eq, operator.ne, operator.lt, operator.le, operator.gt, operator.ge]


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
@pytest.mark.parametrize("op", OPS, ids=lambda f: f.__name__)
def test_comparisons_raise(case, op):
    a, b = CASES[case]
    with pytest.raises(InconclusiveError):
        op(a, b)


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_bool_raises(case):
    a, _ = CASES[case]
    with pytest.raises(InconclusiveError):
        bool(a)
    with pytest.raises(InconclusiveError):
        if a:  # noqa: SIM108 - the implicit bool() is the point
            pass


def test_reflected_comparison_with_float_raises():
    with pytest.raises(InconclusiveError):
        _ = 1.0 < Interval(0.0, 2.0)
    with pytest.raises(InconclusiveError):
        _ = 1.0 == Interval(1.0)


@pytest.mark.parametrize("left", [np.float64(1.0), np.array([1.0, 2.0])], ids=["np.float64", "ndarray"])
@pytest.mark.parametrize("op", OPS, ids=lambda f: f.__name__)
def test_numpy_left_operand_defers_and_raises(left, op):
    with pytest.raises(InconclusiveError):
        op(left, Interval(0.0, 2.0))


def test_message_names_the_safe_functions():
    with pytest.raises(InconclusiveError, match=r"certainly_.*possibly_|possibly_.*certainly_"):
        _ = Interval(0.0, 1.0) < Interval(2.0, 3.0)


def test_is_a_type_error_and_intervals_are_unhashable():
    assert issubclass(InconclusiveError, TypeError)
    with pytest.raises(TypeError):
        hash(Interval(1.0))


def test_membership_in_a_list_raises():
    """``in`` on a list compares with ==, which must not quietly answer."""
    with pytest.raises(InconclusiveError):
        _ = Interval(1.0) in [Interval(0.0, 2.0)]


def test_safe_functions_answer():
    a, b = Interval(0.0, 1.0), Interval(2.0, 3.0)
    assert bool(iv.certainly_lt(a, b)) and not bool(iv.certainly_lt(b, a))
    assert bool(iv.possibly_zero(a)) and not bool(iv.possibly_zero(b))
    assert bool(iv.subset(a, Interval(-1.0, 1.0)))
