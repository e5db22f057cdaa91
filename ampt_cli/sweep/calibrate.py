"""``calibrate``: the ετ range a recording supports, by batched bisection.

The paper leaves the choice of ετ open.  For one recording this module
finds, to an absolute tolerance ``tol`` (in % of τmax, like ετ itself):

* the smallest ετ at which the run is not ``empty`` (below it the bounds
  are provably too small: the models and the log contradict each other);
* the ranges of ετ that give ``success``.

The verdict need not be monotone in ετ (a wider torque bound widens every
enclosure: success can turn into diverged; Algorithm 1's inflation is a
heuristic), so the search does not assume it:

1. **scan**: ``grid`` values evenly spaced over ``[lo, hi]``, all tracked in
   one batch;
2. **bisect every boundary**: each pair of neighbouring values with
   different verdicts is a bracket; each round puts ``m`` interior values
   into every bracket still wider than ``tol`` (``m`` = the round budget
   shared among the brackets, at least 1, and no more than the
   ``ceil(width / tol) - 1`` values that reach ``tol`` at once), tracks the
   whole round as one batch, and keeps each sub-bracket whose ends differ;
3. stop when every bracket is at most ``tol`` wide.

A verdict island narrower than the scan spacing can be missed (a finer
``grid`` finds it).  Every bound reported is a value that was tracked, with
its neighbour on the other side of the boundary: ``ampt track --tau`` at
those two values gives the two verdicts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ampt_cli.errors import InputError

__all__ = ["Calibration", "calibrate", "ROUND_BUDGET", "DEFAULT_RANGE", "DEFAULT_GRID", "DEFAULT_TOLERANCE"]

ROUND_BUDGET = 8  # runs per bisection round (one batch)
DEFAULT_RANGE = (0.0, 40.0)
DEFAULT_GRID = 9
DEFAULT_TOLERANCE = 0.5


@dataclass
class Calibration:
    """The outcome of :func:`calibrate` (``to_dict`` is what ``--json`` prints)."""

    log: str
    config: str
    tolerance: float
    lo: float
    hi: float
    grid: int
    verdicts: dict[float, str]
    runs: int
    rounds: int
    seconds: float
    boundaries: list[dict] = field(default_factory=list)
    effort_max: str = "tau_max"  # what ετ is a share of: tau_max (motors), f_max (linear actuators)

    def _points(self) -> list[tuple[float, str]]:
        return sorted(self.verdicts.items())

    @property
    def min_not_empty(self) -> dict[str, Any]:
        """``{"tau", "empty_at"}``: the first tracked ετ not empty and the empty one just below."""
        pts = self._points()
        for i, (t, v) in enumerate(pts):
            if v != "empty":
                return {"tau": t, "empty_at": pts[i - 1][0] if i else None}
        return {"tau": None, "empty_at": pts[-1][0] if pts else None}

    @property
    def success_ranges(self) -> list[dict[str, Any]]:
        """Maximal runs of tracked values with ``success``, with their outer neighbours."""
        pts = self._points()
        out, i = [], 0
        while i < len(pts):
            if pts[i][1] != "success":
                i += 1
                continue
            j = i
            while j + 1 < len(pts) and pts[j + 1][1] == "success":
                j += 1
            out.append({
                "from": pts[i][0], "to": pts[j][0],
                "below": pts[i - 1][0] if i else None, "below_verdict": pts[i - 1][1] if i else None,
                "above": pts[j + 1][0] if j + 1 < len(pts) else None,
                "above_verdict": pts[j + 1][1] if j + 1 < len(pts) else None,
            })
            i = j + 1
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "log": self.log,
            "config": self.config,
            "tolerance": self.tolerance,
            "range": [self.lo, self.hi],
            "grid": self.grid,
            "effort_max": self.effort_max,
            "min_not_empty": self.min_not_empty,
            "success_ranges": self.success_ranges,
            "boundaries": self.boundaries,
            "runs": self.runs,
            "rounds": self.rounds,
            "seconds": self.seconds,
            "verdicts": [{"tau_percent": t, "verdict": v} for t, v in self._points()],
        }


def _brackets(verdicts: dict[float, str], tol: float, only_wide: bool) -> list[tuple[float, float]]:
    pts = sorted(verdicts.items())
    out = []
    for (a, va), (b, vb) in zip(pts, pts[1:]):
        if va != vb and (b - a > tol or not only_wide):
            out.append((a, b))
    return out


def _interior(a: float, b: float, m: int) -> list[float]:
    return [a + (b - a) * (i + 1) / (m + 1) for i in range(m)]


def calibrate(
    log: str | Path,
    config: str | Path,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
    lo: float = DEFAULT_RANGE[0],
    hi: float = DEFAULT_RANGE[1],
    grid: int = DEFAULT_GRID,
    overrides: dict | None = None,
    budget: int = ROUND_BUDGET,
    on_round: Callable[[int, int], None] | None = None,
) -> Calibration:
    """Find the ετ bounds of one recording (algorithm in the module docstring).

    Parameters
    ----------
    log : path
        The recording; its overlay is merged over ``config`` as for ``ampt track``.
    config : path
        Main TOML configuration.
    tolerance : float
        Width (% of τmax) under which a boundary's bracket is final.
    lo, hi : float
        Range of the scan (% of τmax), ``0 <= lo < hi``.
    grid : int
        Values of the first scan (>= 2).
    overrides : dict, optional
        Parsed ``--set`` items.
    budget : int
        Runs per bisection round (each round is one batch).
    on_round : callable, optional
        ``on_round(round_number, runs_in_round)`` before each batch.

    Raises
    ------
    AmptError
        Bad parameters, configuration or recording.
    """
    from ampt_cli.config import config_for_log
    from ampt_cli.io import read_recording
    from ampt_cli.pipeline import prepare_run
    from ampt_cli.robots import make_robot
    from ampt_cli.tracker import TrackOptions, track_batch

    if not (math.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"--tolerance: {tolerance:g} is not a width > 0 (expected e.g. 0.5, in % of tau_max)")
    if not (0 <= lo < hi and math.isfinite(hi)):
        raise InputError(f"--range: {lo:g},{hi:g} is not 0 <= LO < HI (expected e.g. 0,40)")
    if grid < 2:
        raise InputError(f"--grid: {grid} values cannot bracket anything (expected >= 2)")
    t0 = time.perf_counter()
    cfg = config_for_log(config, log, overrides)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder, tau_max=robot.tau_max)
    options = TrackOptions.from_settings(cfg.tracker, robot.param_names)
    verdicts: dict[float, str] = {}
    rounds = 0

    def evaluate(taus: list[float]) -> None:
        nonlocal rounds
        taus = [t for t in dict.fromkeys(taus) if t not in verdicts]
        if not taus:
            return
        rounds += 1
        if on_round is not None:
            on_round(rounds, len(taus))
        specs = [prepare_run(rec, cfg, robot, tau_percent=t) for t in taus]
        outcomes = track_batch(robot, specs, options, keep_rows=False)
        verdicts.update((t, o.verdict) for t, o in zip(taus, outcomes))

    evaluate([lo + (hi - lo) * i / (grid - 1) for i in range(grid)])
    while True:
        wide = _brackets(verdicts, tolerance, only_wide=True)
        if not wide:
            break
        share = max(1, budget // len(wide))
        before = len(verdicts)
        # as many interior values as the share allows, but no more than reach tol in this round
        evaluate([t for a, b in wide for t in _interior(a, b, min(share, math.ceil((b - a) / tolerance) - 1))])
        if len(verdicts) == before:  # floating-point floor: the brackets cannot shrink further
            break
    boundaries = [
        {"below": a, "below_verdict": verdicts[a], "above": b, "above_verdict": verdicts[b], "width": b - a}
        for a, b in _brackets(verdicts, tolerance, only_wide=False)
    ]
    return Calibration(
        log=str(log), config=cfg.source, tolerance=float(tolerance), lo=float(lo), hi=float(hi), grid=int(grid),
        verdicts=verdicts, runs=len(verdicts), rounds=rounds, seconds=time.perf_counter() - t0,
        boundaries=boundaries, effort_max="f_max" if cfg.log.joint_kind == "prismatic" else "tau_max",
    )
