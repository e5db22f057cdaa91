"""Algorithm 1 (Appendix B): the flow of a second-order differential inclusion.

For ẍ ∈ F(x, ẋ) from x(0) ∈ x0, ẋ(0) ∈ v0 over [0, h], a guess box
(xG, vG) that satisfies

    xU = x0 + [0, h] v0 + ([0, h]² / 2) F(xG, vG)  ⊂ int(xG)        (41)
    vU = v0 + [0, h] F(xG, vG)                      ⊂ int(vG)        (42)

encloses every trajectory over the whole step (Theorem 1), and then

    x(h) ∈ x0 + h v0 + (h²/2) F(xU, vU),   ẋ(h) ∈ v0 + h F(xU, vU)   (43, 44).

The guess starts at (x0, v0) and is inflated (mid + δ (box − mid) + ε [−1, 1])
until the strict inclusion holds, at most ``kmax`` times.  Once it holds,
``refine`` more passes with the proven box as guess tighten it (each stays an
enclosure: the trajectory lies in xU, so ẍ ∈ F(xU, vU) all along); the
paper's loop keeps iterating to kmax, which costs time for little gain.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ampt_cli.interval import Interval, inflate, interior, intersect, mul, sqr
from ampt_cli.interval._round import up

__all__ = ["FlowResult", "enclose_flow"]


@dataclass
class FlowResult:
    """Per batch row: proven whole-step and end-of-step enclosures.

    ``proved`` false means no enclosure could be proved (verdict diverged);
    ``empty`` true means F was empty on a box containing the initial state:
    the models and the bounds contradict each other (verdict empty).
    Rows that are neither proved nor empty carry meaningless boxes.
    """

    x_end: Interval
    v_end: Interval
    x_whole: Interval
    v_whole: Interval
    proved: np.ndarray
    empty: np.ndarray
    iterations: np.ndarray


def _rows_empty(a: Interval) -> np.ndarray:
    return np.any(np.isnan(a.lo), axis=-1)


def enclose_flow(
    x0: Interval,
    v0: Interval,
    h: Interval,
    accel: Callable[[Interval, Interval], Interval],
    kmax: int = 10,
    delta: float = 1.1,
    eps: float = 1e-10,
    refine: int = 1,
) -> FlowResult:
    """Enclose the flow over one step for a batch of initial boxes.

    Parameters
    ----------
    x0, v0 : Interval (B, n)
        Initial pose and velocity boxes.
    h : Interval (B,)
        Step lengths (the true step lies in ``h``; ``h.hi`` is used for
        ``[0, h]`` and the whole interval for the end-of-step formulas).
    accel : callable
        ``accel(x, v) -> Interval (B, n)``: an enclosure of F over the boxes,
        empty rows where no acceleration is consistent.
    """
    b = x0.shape[0]
    h_col = Interval._unsafe(h.lo[:, None], h.hi[:, None])
    t = Interval._unsafe(np.zeros_like(h_col.hi), h_col.hi)  # [0, h]
    t2 = Interval._unsafe(np.zeros_like(h_col.hi), up(up(h_col.hi * h_col.hi) / 2.0))  # [0, h]²/2
    xg, vg = x0.copy(), v0.copy()
    proved = np.zeros(b, dtype=bool)
    empty = np.zeros(b, dtype=bool)
    iterations = np.zeros(b, dtype=np.int32)
    extra = np.zeros(b, dtype=np.int32)
    for _ in range(kmax):
        todo = ~proved & ~empty
        refining = proved & ~empty & (extra < refine)
        if not np.any(todo | refining):
            break
        # each row's own history decides what it does, so a row's result
        # does not depend on the other rows of the batch
        xi, vi = inflate(xg, delta, eps), inflate(vg, delta, eps)
        xg = _where_rows(todo, xi, xg)
        vg = _where_rows(todo, vi, vg)
        fg = accel(xg, vg)
        dead = _rows_empty(fg) & (todo | refining)
        empty |= dead
        proved &= ~dead
        xu = x0 + mul(t, v0) + mul(t2, fg)
        vu = v0 + mul(t, fg)
        # an unbounded box is trivially "inside" another: only finite ones prove anything
        finite = np.all(np.isfinite(xu.lo) & np.isfinite(xu.hi) & np.isfinite(vu.lo) & np.isfinite(vu.hi), axis=-1)
        ok = np.all(interior(xu, xg), axis=-1) & np.all(interior(vu, vg), axis=-1) & finite & ~dead
        iterations += (todo & ~dead).astype(np.int32)
        refine_now = refining & ~dead
        extra += refine_now.astype(np.int32)
        proved |= todo & ok
        # unproven rows go on from xU; refining rows keep xU ∩ xG, both of
        # which hold the trajectory (xG does by Theorem 1, xU by Taylor);
        # finished rows stay as they are
        go = todo & ~dead
        xg = _where_rows(refine_now, intersect(xu, xg), _where_rows(go, xu, xg))
        vg = _where_rows(refine_now, intersect(vu, vg), _where_rows(go, vu, vg))
    fu = accel(xg, vg)
    empty |= _rows_empty(fu) & proved
    proved &= ~empty
    half_h2 = mul(sqr(h_col), Interval(0.5))
    x_end = x0 + mul(h_col, v0) + mul(half_h2, fu)
    v_end = v0 + mul(h_col, fu)
    return FlowResult(x_end, v_end, xg, vg, proved, empty, iterations)


def _where_rows(mask: np.ndarray, a: Interval, b: Interval) -> Interval:
    m = mask[:, None]
    return Interval._unsafe(np.where(m, a.lo, b.lo), np.where(m, a.hi, b.hi))
