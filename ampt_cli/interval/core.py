"""The batched interval type.

An :class:`Interval` holds two float64 arrays of one shape, the lower and the
upper bounds; any shape works and the leading axes are batch axes (a single
run is a batch of one).  The empty interval is NaN in both bounds, so it
propagates through arithmetic without special cases; unbounded intervals use
``-inf`` / ``+inf`` bounds (infinities are never members).

Comparisons between intervals have no certain answer when they overlap, so
``==``, ``<`` and ``bool()`` raise :class:`InconclusiveError`; use the
``certainly_*`` / ``possibly_*`` functions of ``interval.setops``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Interval", "InconclusiveError", "as_interval", "empty", "entire", "stack", "concat"]


class InconclusiveError(TypeError):
    """A comparison of intervals was asked for a plain bool."""


class Interval:
    """Batched closed real intervals ``[lo, hi]`` (shape = ``lo.shape``).

    Parameters
    ----------
    lo, hi : array_like
        Bounds, broadcast to one shape.  ``hi`` defaults to ``lo`` (a point
        interval of exactly representable doubles).  Entries with
        ``lo > hi`` or a NaN bound become empty.

    Notes
    -----
    A Python float is taken as the exact double it is: ``Interval(0.1)`` is
    *not* an enclosure of one tenth.  Use ``interval.constants`` for decimals.
    """

    __slots__ = ("lo", "hi")
    __array_priority__ = 100  # make ndarray <op> Interval defer to us

    def __init__(self, lo, hi=None):
        lo = np.asarray(lo, dtype=np.float64)
        hi = lo if hi is None else np.asarray(hi, dtype=np.float64)
        lo, hi = np.broadcast_arrays(lo, hi)
        bad = ~(lo <= hi) | (lo == np.inf) | (hi == -np.inf)
        if np.any(bad):
            lo = np.where(bad, np.nan, lo)
            hi = np.where(bad, np.nan, hi)
        else:
            lo, hi = lo.copy(), hi.copy()
        self.lo = lo
        self.hi = hi

    @classmethod
    def _unsafe(cls, lo, hi) -> "Interval":
        """Build without checks or copies.

        Danger: the caller guarantees ``lo <= hi`` (or NaN in both) and
        float64 arrays of one shape.  Used by the operations themselves.
        """
        obj = object.__new__(cls)
        obj.lo = lo
        obj.hi = hi
        return obj

    # -- array-like behaviour -------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        return self.lo.shape

    @property
    def ndim(self) -> int:
        return self.lo.ndim

    @property
    def size(self) -> int:
        return self.lo.size

    def __len__(self) -> int:
        return len(self.lo)

    def __getitem__(self, key) -> "Interval":
        lo = self.lo[key]
        # a point keeps one array for both bounds (arithmetic's fast path)
        return Interval._unsafe(lo, lo if self.lo is self.hi else self.hi[key])

    def __setitem__(self, key, value) -> None:
        value = as_interval(value)
        if self.lo is self.hi:  # a point sharing one array (as_interval): writing lo would also write hi
            self.lo, self.hi = self.lo.copy(), self.hi.copy()
        self.lo[key] = value.lo
        self.hi[key] = value.hi

    def reshape(self, *shape) -> "Interval":
        return Interval._unsafe(self.lo.reshape(*shape), self.hi.reshape(*shape))

    def broadcast_to(self, shape) -> "Interval":
        return Interval._unsafe(np.broadcast_to(self.lo, shape), np.broadcast_to(self.hi, shape))

    def swapaxes(self, a: int, b: int) -> "Interval":
        return Interval._unsafe(np.swapaxes(self.lo, a, b), np.swapaxes(self.hi, a, b))

    def copy(self) -> "Interval":
        return Interval._unsafe(self.lo.copy(), self.hi.copy())

    def __repr__(self) -> str:
        if self.ndim == 0:
            return f"Interval([{self.lo!r}, {self.hi!r}])"
        return f"Interval(shape={self.shape}, lo={self.lo!r}, hi={self.hi!r})"

    # -- arithmetic (implemented in interval.arithmetic) -----------------
    def __add__(self, other):
        from ampt_cli.interval.arithmetic import add

        return add(self, other)

    __radd__ = __add__

    def __sub__(self, other):
        from ampt_cli.interval.arithmetic import sub

        return sub(self, other)

    def __rsub__(self, other):
        from ampt_cli.interval.arithmetic import sub

        return sub(as_interval(other), self)

    def __mul__(self, other):
        from ampt_cli.interval.arithmetic import mul

        return mul(self, other)

    __rmul__ = __mul__

    def __truediv__(self, other):
        from ampt_cli.interval.arithmetic import div

        return div(self, other)

    def __rtruediv__(self, other):
        from ampt_cli.interval.arithmetic import div

        return div(as_interval(other), self)

    def __neg__(self):
        return Interval._unsafe(-self.hi, -self.lo)

    def __pos__(self):
        return self

    # -- no quiet booleans ------------------------------------------------
    def _inconclusive(self, *_args):
        raise InconclusiveError(
            "comparing intervals has no certain answer; use interval.certainly_* / possibly_* "
            "(e.g. certainly_lt, certainly_pos, possibly_zero, subset, contains)"
        )

    __eq__ = __ne__ = __lt__ = __le__ = __gt__ = __ge__ = __bool__ = _inconclusive
    __hash__ = None  # type: ignore[assignment]


def as_interval(x) -> Interval:
    """``x`` itself if it is an Interval, else the point interval of its doubles."""
    if isinstance(x, Interval):
        return x
    a = np.asarray(x, dtype=np.float64)
    if np.any(np.isinf(a)):
        raise ValueError("infinities are not members of an interval")
    return Interval._unsafe(a, a)


def empty(shape=()) -> Interval:
    """Empty intervals of a given shape."""
    return Interval._unsafe(np.full(shape, np.nan), np.full(shape, np.nan))


def entire(shape=()) -> Interval:
    """The whole real line, of a given shape."""
    return Interval._unsafe(np.full(shape, -np.inf), np.full(shape, np.inf))


def stack(items, axis: int = -1) -> Interval:
    """Stack intervals (or floats) along a new axis, like ``np.stack``."""
    items = [as_interval(i) for i in items]
    shape = np.broadcast_shapes(*(i.shape for i in items))
    lo = np.stack([np.broadcast_to(i.lo, shape) for i in items], axis=axis)
    hi = np.stack([np.broadcast_to(i.hi, shape) for i in items], axis=axis)
    return Interval._unsafe(lo, hi)


def concat(items, axis: int = 0) -> Interval:
    """Concatenate intervals along an existing axis, like ``np.concatenate``."""
    items = [as_interval(i) for i in items]
    return Interval._unsafe(
        np.concatenate([i.lo for i in items], axis=axis), np.concatenate([i.hi for i in items], axis=axis)
    )
