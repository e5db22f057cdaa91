"""Rigorous batched interval arithmetic (knows nothing of robots).

The public surface, one family per module:
"""

from ampt_cli.interval.arithmetic import add, div, isum, mul, neg, recip, scale, sqr, sub
from ampt_cli.interval.constants import HALF_PI, PI, TWO_PI, enclose_decimal, enclose_fraction
from ampt_cli.interval.core import InconclusiveError, Interval, as_interval, concat, empty, entire, stack
from ampt_cli.interval.elementary import TRIG_ULPS, cos, iabs, imax, imin, sign, sin, sqrt
from ampt_cli.interval.linalg import det2, det3, gauss_seidel, matmul, matvec, newton_step, point_inverse
from ampt_cli.interval.reverse import abs_rev, add_rev, mul_rev, sqr_rev
from ampt_cli.interval.setops import (
    certainly_lt,
    certainly_neg,
    certainly_pos,
    contains,
    hull,
    inflate,
    interior,
    intersect,
    is_empty,
    mag,
    max_width,
    mid,
    possibly_zero,
    rad,
    split,
    subset,
    width,
)

__all__ = [
    # core
    "Interval", "InconclusiveError", "as_interval", "empty", "entire", "stack", "concat",
    # constants
    "enclose_decimal", "enclose_fraction", "PI", "TWO_PI", "HALF_PI",
    # arithmetic
    "add", "sub", "mul", "div", "neg", "sqr", "recip", "isum", "scale",
    # elementary
    "sqrt", "sin", "cos", "iabs", "sign", "imin", "imax", "TRIG_ULPS",
    # set operations and measures
    "hull", "intersect", "is_empty", "width", "max_width", "mid", "rad", "mag", "contains",
    "subset", "interior", "inflate", "certainly_pos", "certainly_neg", "certainly_lt",
    "possibly_zero", "split",
    # reverse projections
    "sqr_rev", "mul_rev", "add_rev", "abs_rev",
    # linear algebra
    "matvec", "matmul", "det2", "det3", "point_inverse", "gauss_seidel", "newton_step",
]
