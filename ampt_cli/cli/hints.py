"""What to try next after a run that certified nothing (``ampt track``, ``ampt stream``).

A verdict other than success says why in ``reason``; these lines say what
the user can change.  When the tracker has judged the limit of the run
(``summary["limit"]``: ``kind`` undecidable / missed / unknown and a
``text``), its kind chooses the hint; otherwise the hint depends on the
verdict alone.
"""

from __future__ import annotations

__all__ = ["both_modes_remain", "next_steps"]


def both_modes_remain(s: dict) -> bool:
    """Diverged with a box of each assembly mode still consistent at the end."""
    return s.get("verdict") != "success" and len({b["mode"] for b in s.get("branches", [])} & {1, -1}) == 2


def next_steps(s: dict, log: str) -> str | None:
    """One line: what to try after this verdict (``None`` after a success)."""
    verdict = s.get("verdict")
    calibrate = f"ampt calibrate {log}"
    if verdict == "success" or verdict not in ("diverged", "empty"):
        return None
    if verdict == "empty":
        return (f"the bounds are too small for this recording: `{calibrate}` gives the smallest ετ that is "
                "not empty (a larger --tau), or widen the geometry intervals")
    limit = s.get("limit") or {}
    kind = limit.get("kind")
    if kind == "undecidable":
        return ("no sound method can tell a crossing from a turn-back this close to the Type 2 locus with these "
                "bounds: tighter geometry intervals ([robot.geometry]) or a finer encoder would; a lower --tau "
                "will not")
    if both_modes_remain(s):
        what = "the data could separate the modes: " if kind == "missed" else ""
        return (f"{what}`{calibrate}` finds the ετ range that certifies, if any; a lower --tau (ετ) lets the "
                "dynamic model refute the wrong mode")
    return (f"`{calibrate}` finds the ετ range that certifies, if any (a lower --tau keeps the boxes narrower); "
            "see docs/tracker.md, Verdicts")
