"""Set tracking: the state of a run is a union of (pose, velocity) boxes.

One box per run cannot hold two assembly branches: near a Type 2
singularity the velocity along the uncontrolled direction is unobservable
from the joint rates, the hull of the surviving cells then holds the true
branch and the reflected one (same joint angles, other sign of det A), and
it grows until the run diverges.  Keeping a list of boxes, each propagated by
Algorithm 1 and contracted as before, lets each branch stay tight and lets a
branch be refuted on its own.

The rules applied after each step (``UnionRules``; the reference
implementation is here, in numpy, and the compiled driver reproduces it float
for float):

1. **Group** the surviving contraction cells of each box by the sign of
   det A (``contraction.contract_groups``): up to three boxes, +1, -1 and
   undecided, each the hull of its cells.  The groups cover every surviving
   cell, so nothing consistent is lost.
2. **Split**: a box that is undecided (det A may vanish on it) or whose
   normalised width exceeds ``split_width`` is bisected at the midpoint of its
   widest normalised coordinate, and both halves are contracted again with
   the joints of the step's end (then grouped).  Normalised width: a pose
   width as it is (m), a velocity width times ``split_horizon`` (s), so with
   10 ms 1 mm of pose weighs as much as 0.1 m/s.  ``split_passes`` passes per
   step; in a pass the candidates are taken widest first, at most as many as
   the cap leaves room for at the start of the pass.
3. **Merge** while a run holds more than ``max_boxes`` boxes: the pair whose
   hull has the smallest normalised width, pairs of opposite certified modes
   last; the hull of two modes is undecided (mode 0).
4. A box whose step cannot be proved is **bisected and retried** (its box at
   the start of the step, up to ``retry_depth`` times), never dropped.

A box is **refuted** (dropped, and recorded with the step, the mode it held
and the cause) when its acceleration enclosure is empty (``dynamics``), when
its predicted box lies outside the workspace (``workspace``) or when no cell
survives its contraction (``loop closure``).  Every refutation is a
consequence of the models and the bounds: a refuted box held no state
consistent with them.

**Geometry branches** (``[tracker.geometry_branches]``, none by default).
The geometry ξ is constant over a run, but a box contracted with the whole
geometry box re-chooses ξ at every step: near the locus its pose then spans
every stand-off the geometry box allows, and the "no crossing" alternative
survives on poses that belong to no single ξ.  With branches, the geometry
box is cut into cells, each box carries one cell (its *branch*, ``geo``:
0 = the whole box, 1..G the cells) and is predicted and contracted with that
cell only, for the whole run: the initial box is contracted in each cell at
sample 0.  Boxes of two branches are merged only to respect the cap, pairs of one
branch first, and their hull falls back to branch 0.  Sound: the cells cover
the geometry box, so the branch holding the true ξ holds the true state, and
a box never moves from one cell to another (only to the whole box).

``max_boxes = 1`` is the one-box tracker of the first round, unchanged:
no grouping, split, merge or retry, a predicted box outside the workspace
ends the run ``diverged``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ampt_cli.interval import Interval
from ampt_cli.tracker.contraction import cut_cells
from ampt_cli.tracker.status import CAUSES  # why a box was refuted, in the order of the refutation counters

__all__ = [
    "UnionRules",
    "CAUSES",
    "Boxes",
    "normalised_widths",
    "bisect_rows",
    "split_order",
    "merge_to_cap",
    "absorb",
    "weights",
    "scaled_width",
    "geometry_branches",
    "verdict_width",
]


def verdict_width(x: Interval, geo: np.ndarray, scale=None) -> float:
    """The pose width the success width is held to: the largest hull over the boxes of one geometry branch.

    The hull of boxes of two geometry cells also spans what the geometry
    itself leaves open (the same joints put the platform elsewhere for each
    ξ), which no tracker can shrink; within one branch it is the tracking's
    own uncertainty.  Without branches (every box in branch 0) it is the
    hull of the union, as before.
    """
    from ampt_cli.interval import width

    s = np.ones(x.shape[-1]) if scale is None else np.asarray(scale, dtype=np.float64)
    out = 0.0
    for g in np.unique(geo):
        sel = geo == g
        lo, hi = x.lo[sel].min(axis=0), x.hi[sel].max(axis=0)
        out = max(out, float(np.max(width(Interval._unsafe(lo, hi)) * s)))
    return out


def geometry_branches(params: Interval, parts: dict[int, int]) -> list[Interval]:
    """The branches' geometry boxes: ``[params, cell 1, ..., cell G]`` (``compiled.branch_tables``).

    The cells cut ``params (p,)`` by ``parts`` (index -> count; the last
    parameter varies fastest, as ``contraction.cut_cells``); no part above 1:
    only the whole box.
    """
    splits = tuple(int(parts.get(i, 1)) for i in range(params.shape[-1]))
    out = [params]
    if any(s > 1 for s in splits):
        cells = cut_cells(params[None, :], splits)[0]
        out += [Interval._unsafe(cells.lo[c].copy(), cells.hi[c].copy()) for c in range(cells.shape[0])]
    return out

@dataclass(frozen=True)
class UnionRules:
    """``[tracker]`` settings of set tracking (docs/configuration.md)."""

    max_boxes: int = 1
    split_width: float = 0.01  # m, normalised width above which a box is bisected
    split_horizon: float = 0.01  # s, weight of a velocity width in the normalised width
    split_passes: int = 2
    retry_depth: int = 2
    absorb: float = 0.1  # a box sticking out of another of its mode by at most this fraction of its widths merges

    @property
    def union(self) -> bool:
        return self.max_boxes > 1


@dataclass
class Boxes:
    """Boxes of runs, one per row: pose, velocity, owner run, and what the last contraction said."""

    x: Interval  # (N, n)
    v: Interval  # (N, n)
    owner: np.ndarray  # (N,) run index
    mode: np.ndarray  # (N,) int8: +1 / -1 certified over the box, 0 undecided
    unique: np.ndarray  # (N,) bool
    near_type1: np.ndarray  # (N,) bool
    cells: np.ndarray  # (N,) int64 surviving cells behind the box
    geo: np.ndarray | None = None  # (N,) int64 geometry branch (0: the whole geometry box)

    def __post_init__(self) -> None:
        if self.geo is None:
            self.geo = np.zeros(len(self.owner), np.int64)

    def __len__(self) -> int:
        return len(self.owner)

    def take(self, idx) -> "Boxes":
        idx = np.asarray(idx, dtype=np.int64)
        return Boxes(
            Interval._unsafe(self.x.lo[idx], self.x.hi[idx]),
            Interval._unsafe(self.v.lo[idx], self.v.hi[idx]),
            self.owner[idx],
            self.mode[idx],
            self.unique[idx],
            self.near_type1[idx],
            self.cells[idx],
            self.geo[idx],
        )

    @staticmethod
    def concat(parts: list["Boxes"], n: int) -> "Boxes":
        if not parts:
            z = np.empty((0, n))
            return Boxes(
                Interval._unsafe(z, z.copy()), Interval._unsafe(z.copy(), z.copy()), np.empty(0, np.int64),
                np.empty(0, np.int8), np.empty(0, bool), np.empty(0, bool), np.empty(0, np.int64),
            )
        return Boxes(
            Interval._unsafe(np.concatenate([p.x.lo for p in parts]), np.concatenate([p.x.hi for p in parts])),
            Interval._unsafe(np.concatenate([p.v.lo for p in parts]), np.concatenate([p.v.hi for p in parts])),
            np.concatenate([p.owner for p in parts]),
            np.concatenate([p.mode for p in parts]),
            np.concatenate([p.unique for p in parts]),
            np.concatenate([p.near_type1 for p in parts]),
            np.concatenate([p.cells for p in parts]),
            np.concatenate([p.geo for p in parts]),
        )


def weights(n: int, horizon: float, scale=None) -> np.ndarray:
    """``(2n,)``: what a unit of each pose and velocity coordinate weighs in m.

    ``scale`` (``robot.pose_scale``, m per unit of each pose coordinate: 1
    for a position, a platform radius for an angle) times 1 for the pose,
    times ``horizon`` for the velocity.
    """
    s = np.ones(n) if scale is None else np.asarray(scale, dtype=np.float64)
    return np.concatenate([s, horizon * s])


def normalised_widths(x: Interval, v: Interval, horizon: float, scale=None) -> np.ndarray:
    """``(N, 2n)``: the pose widths, then the velocity widths times ``horizon``, in m (:func:`weights`)."""
    w = weights(x.shape[-1], horizon, scale)
    n = x.shape[-1]
    return np.concatenate([(x.hi - x.lo) * w[:n], (v.hi - v.lo) * w[n:]], axis=-1)


def scaled_width(a: Interval, scale=None) -> np.ndarray:
    """``interval.max_width`` with each coordinate weighed by ``scale`` (m per unit)."""
    from ampt_cli.interval import width

    s = np.ones(a.shape[-1]) if scale is None else np.asarray(scale, dtype=np.float64)
    return np.max(width(a) * s, axis=-1)


def bisect_rows(x: Interval, v: Interval, horizon: float, scale=None) -> tuple[Interval, Interval]:
    """Both halves of every row, cut at the midpoint of its widest normalised coordinate.

    Returns ``(x, v)`` of ``2N`` rows: row ``2i`` the lower half of row ``i``,
    ``2i + 1`` its upper half.  The midpoint is ``lo + (hi - lo) / 2``
    rounded to nearest; both halves share it, so they cover the row.
    """
    w = normalised_widths(x, v, horizon, scale)
    n = x.shape[-1]
    axis = np.argmax(w, axis=-1)  # first of equal widths
    lo = np.concatenate([x.lo, v.lo], axis=-1)
    hi = np.concatenate([x.hi, v.hi], axis=-1)
    rows = np.arange(len(axis))
    cut = lo[rows, axis] + (hi[rows, axis] - lo[rows, axis]) * 0.5
    lo2 = np.repeat(lo, 2, axis=0)
    hi2 = np.repeat(hi, 2, axis=0)
    hi2[2 * rows, axis] = cut
    lo2[2 * rows + 1, axis] = cut
    return Interval._unsafe(lo2[:, :n], hi2[:, :n]), Interval._unsafe(lo2[:, n:], hi2[:, n:])


def split_order(boxes: Boxes, rows: np.ndarray, rules: UnionRules, room: int, scale=None) -> list[int]:
    """Which of ``rows`` (one run's boxes) to bisect in a pass: at most ``room``, widest first.

    A box is a candidate when it is undecided or its normalised width exceeds
    ``split_width``; ties keep the row order.
    """
    if room <= 0 or len(rows) == 0:
        return []
    w = normalised_widths(boxes.x, boxes.v, rules.split_horizon, scale)[rows].max(axis=-1)
    want = (boxes.mode[rows] == 0) | (w > rules.split_width)
    cand = [int(r) for r in rows[want]]
    cand.sort(key=lambda r: -float(w[np.flatnonzero(rows == r)[0]]))  # stable: ties keep the row order
    return cand[:room]


def _pair_cost(a: int, b: int, lo: np.ndarray, hi: np.ndarray, mode: np.ndarray, geo: np.ndarray):
    """Opposite certified modes last, then two geometry branches, then the normalised hull width."""
    rank = 2 * int(mode[a] * mode[b] < 0) + int(geo[a] != geo[b])
    width = float(np.max(np.maximum(hi[a], hi[b]) - np.minimum(lo[a], lo[b])))
    return (rank, width)


def _merge_into(boxes: Boxes, a: int, b: int, lo: np.ndarray, hi: np.ndarray) -> None:
    """Box ``a`` becomes the hull of ``a`` and ``b`` (mode 0 unless equal)."""
    boxes.x.lo[a] = np.minimum(boxes.x.lo[a], boxes.x.lo[b])
    boxes.x.hi[a] = np.maximum(boxes.x.hi[a], boxes.x.hi[b])
    boxes.v.lo[a] = np.minimum(boxes.v.lo[a], boxes.v.lo[b])
    boxes.v.hi[a] = np.maximum(boxes.v.hi[a], boxes.v.hi[b])
    lo[a] = np.minimum(lo[a], lo[b])
    hi[a] = np.maximum(hi[a], hi[b])
    boxes.mode[a] = boxes.mode[a] if boxes.mode[a] == boxes.mode[b] else 0
    boxes.unique[a] = boxes.unique[a] and boxes.unique[b]
    boxes.near_type1[a] = boxes.near_type1[a] or boxes.near_type1[b]
    boxes.cells[a] = boxes.cells[a] + boxes.cells[b]
    boxes.geo[a] = boxes.geo[a] if boxes.geo[a] == boxes.geo[b] else 0  # the whole geometry box


def _scaled(boxes: Boxes, h: float, scale=None) -> tuple[np.ndarray, np.ndarray]:
    n = boxes.x.shape[-1]
    w = weights(n, h, scale)
    return (np.concatenate([boxes.x.lo * w[:n], boxes.v.lo * w[n:]], axis=-1),
            np.concatenate([boxes.x.hi * w[:n], boxes.v.hi * w[n:]], axis=-1))


def absorb(boxes: Boxes, rows: list[int], rules: UnionRules, scale=None) -> list[int]:
    """Merge the boxes of one run that (almost) hold one another, in list order.

    Box j is absorbed by an earlier box i of the same mode when j sticks out
    of i by at most ``absorb`` times i's width in every normalised coordinate
    (or the other way round, i into j, at i's place).  Split halves that grew
    back into the same solution set are merged this way instead of filling
    the cap with copies.  Modifies ``boxes``; returns the rows kept.
    """
    rows = list(rows)
    lo, hi = _scaled(boxes, rules.split_horizon, scale)
    i = 0
    while i < len(rows):
        j = i + 1
        while j < len(rows):
            a, b = rows[i], rows[j]
            same = boxes.mode[a] == boxes.mode[b] and boxes.geo[a] == boxes.geo[b]
            if same and (_nearly_in(b, a, lo, hi, rules.absorb) or _nearly_in(a, b, lo, hi, rules.absorb)):
                _merge_into(boxes, a, b, lo, hi)
                del rows[j]
                j = i + 1  # a grew: look again at the ones it passed
            else:
                j += 1
        i += 1
    return rows


def _nearly_in(b: int, a: int, lo: np.ndarray, hi: np.ndarray, rho: float) -> bool:
    """Box b lies in box a widened on each side by ``rho`` times a's width."""
    slack = (hi[a] - lo[a]) * rho
    return bool(np.all(lo[b] >= lo[a] - slack) and np.all(hi[b] <= hi[a] + slack))


def merge_to_cap(boxes: Boxes, rows: list[int], rules: UnionRules, scale=None) -> list[int]:
    """Merge one run's boxes (``rows`` into ``boxes``, in order) until at most ``max_boxes`` remain.

    Each merge replaces the pair (i, j), i < j in the list, of lowest cost by
    their hull at i's place and removes j.  Cost: boxes of opposite certified
    modes last, then boxes of two geometry branches, then the normalised
    width of the hull; ties go to the first pair in list order.  Modifies ``boxes`` in place; returns the rows kept.
    """
    rows = list(rows)
    if len(rows) <= rules.max_boxes:
        return rows
    lo, hi = _scaled(boxes, rules.split_horizon, scale)
    while len(rows) > rules.max_boxes:
        best = None
        for i in range(len(rows)):
            for j in range(i + 1, len(rows)):
                c = _pair_cost(rows[i], rows[j], lo, hi, boxes.mode, boxes.geo)
                if best is None or c < best[0]:
                    best = (c, i, j)
        _, i, j = best
        _merge_into(boxes, rows[i], rows[j], lo, hi)
        del rows[j]
    return rows
