"""Refinement: track again, with finer geometry branches, the runs that reach their end undecided.

A run that reaches its last sample without a certificate (both assembly
modes remain consistent, or the final mode or the final width is not
certain) with the geometry branches of the configuration may be decided
by finer ones: the stand-off
at which the "no crossing" alternative can turn back is set by the geometry,
and a smaller geometry cell leaves that alternative a narrower band, so the
dynamics refute it sooner (docs/tracker.md, "Refinement";
``../shared/research/ceiling-findings.md``).  Cutting every run that fine
from the start would cost the whole sweep; cutting only the undecided ones
costs what they need.

Pass p (1 ≤ p ≤ ``refine_passes``) tracks the runs still undecided from
the first sample with every ``geometry_branches`` count multiplied by 2^p,
and ``max_boxes`` by the same factor as the number of cells, so that each
cell keeps as many boxes as before.  A pass's result replaces the run's when
it is conclusive (``success`` or ``empty``), and only then: a run it does not
decide keeps the result of the configuration as written.

Why this is sound: every pass is a complete run of the sound tracker over
the same data and bounds, with a partition of the same geometry box.  Each
pass's final union encloses every trajectory consistent with the data, so a
pass that leaves one mode proves it, whatever another pass says; a pass that
ends ``empty`` proves the bounds inconsistent with the data.  The passes
are deterministic, so the run whose result is taken is tracked once more with
its rows when rows are wanted, and gives the same outcome.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

from ampt_cli.tracker.verdict import LAST_STEP_REASONS

__all__ = ["undecided_at_the_end", "refined_options", "refine"]

CONCLUSIVE = ("success", "empty")


def undecided_at_the_end(outcome) -> bool:
    """Whether a run reached its last step without a certificate (``verdict.end_of_run``'s reasons).

    A run stopped before (a box too wide, out of the workspace, a step not
    proved) is not tracked again.
    """
    return outcome.verdict == "diverged" and outcome.reason.startswith(LAST_STEP_REASONS)


def refined_options(options, p: int):
    """``options`` with the geometry branches of pass ``p``: each count × 2^p, ``max_boxes`` × the cells' growth."""
    factor = 2**p
    branches = {i: n * factor for i, n in options.geometry_branches.items()}
    growth = factor ** len(branches)
    rules = dataclasses.replace(options.rules, max_boxes=options.rules.max_boxes * growth)
    return dataclasses.replace(options, geometry_branches=branches, rules=rules, refine_passes=0)


def refine(robot, runs, options, outcomes, track_once: Callable, on_steps, progress, keep_rows: bool,
           keep_boxes: bool, on_restart) -> None:
    """Replace, in place, the outcome of each undecided run by that of the first pass that decides it.

    ``track_once(robot, runs, options, on_steps, progress, keep_rows,
    keep_boxes)`` is one pass of the tracker (``run._track_once``).  Passes
    run without rows; a run whose pass decides it is tracked again with rows
    (``on_restart(i)`` first) when ``on_steps`` or ``keep_rows`` wants them.
    """
    need_rows = on_steps is not None or keep_rows
    for p in range(1, options.refine_passes + 1):
        todo = [i for i, out in enumerate(outcomes) if undecided_at_the_end(out)]
        if not todo:
            return
        finer = refined_options(options, p)
        trial = track_once(robot, [runs[i] for i in todo], finer, None, progress, False, False)
        won = [(i, out) for i, out in zip(todo, trial) if out.verdict in CONCLUSIVE]
        if need_rows and won:
            index = [i for i, _ in won]
            for i in index if on_restart is not None else ():
                on_restart(i)
            sink = None if on_steps is None else (lambda j, rows: on_steps(index[j], rows))
            again = track_once(robot, [runs[i] for i in index], finer, sink, progress, keep_rows, keep_boxes)
            won = list(zip(index, again))
        what = {"pass": p, "geometry_branches": {robot.param_names[k]: n for k, n in finer.geometry_branches.items()},
                "max_boxes": finer.rules.max_boxes}
        for i, out in won:
            out.refinement = dict(what)
            outcomes[i] = out
