"""When both assembly modes remain: does the run look undecidable, or did the tracker miss it?

A cheap, kinematic estimate for ``summary.json`` ``limit`` (docs/tracker.md,
"The tracker's own limit").  It is a hint for the user, never part of a
verdict: the verdict stays "diverged, both modes remain consistent".

At a joint sample q two forward-kinematics solutions of opposite aspects
(``robot.mode_gap_point``) lie on either side of the Type 2 locus; half their
distance, the *gap*, is
how far the platform is from the fold for that geometry (0 on the locus, and
0 too where the joints are past the fold for that ξ: no solution).

1. The passage: the sample where the gap for the nominal geometry (the
   middle of the box) is smallest.
2. There, the gap for geometries spread over the box (its middle, the
   extremes of each parameter, and corners): ``standoff_mm`` is the
   nominal one, ``separable_mm`` the largest, ``reach`` whether some
   geometry of the box puts these joints on the fold.
3. The time ``band_ms`` the nominal gap stays below ``separable_mm``
   around the passage.  An alternative in the other mode must go in and
   turn back within that band and that time: a uniform deceleration over s
   in T/2 and back needs ẍ = 8 s / T², so about ``force_needed_N`` =
   8 mp s / T² along the uncontrolled direction, where the actuators push
   almost nothing near the locus and the model allows the platform-force
   bound εw.  A crossing passes the band in a few samples (T of 24-72 ms
   on the five-bar's grid: 7-80 N), a turn-back lingers in it (340 ms on
   the shipped bounce: 0.35 N).
4. The kind:
   - no geometry of the box reaches the fold: the other mode is
     kinematically impossible, the data decide: ``missed``;
   - the force needed exceeds εw: the alternative needs more unmodelled
     force than the bounds allow, the data likely decide (a crossing fast
     enough; bench/ceiling.py's oracle finds such runs decidable): ``missed``;
   - otherwise either mode turns within the band with less than εw of
     unmodelled force: no sound method can tell a crossing from a turn-back
     this close to the locus with these bounds (ceiling-findings: after a
     close turn-back the reflected branch needs torques within a few
     0.01 N·m of the true ones): ``undecidable``.

Robots offer it through ``mode_gap_point(q, xi)``; the five-bar does (its
two solutions merge at the fold and vanish past it).  The 3-RPR does not
yet: past a fold its two merged solutions vanish but others remain, so the
distance of the nearest opposite pair jumps instead of reaching 0; its
``limit`` is ``unknown``.

How reliable: an estimate from floats, never part of a verdict.  The
nominal geometry is not the true one, so the band's time is that of the
nominal passage; the actuators' own push along the uncontrolled direction (ετ τmax
times the sine of the distal angles, small near the locus) is left out, so
a run labelled ``undecidable`` near the boundary may be decidable at a
small ετ.  Runs far from the boundary (a fast crossing, a slow turn-back a
few mm from the locus) are labelled as the oracle labels them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["tracker_limit"]

_CORNERS = 128  # geometry corners sampled (all of them for 7 parameters or fewer)


def _geometries(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``(G, P)``: the middle of the box, each parameter's two extremes, and corners (seeded)."""
    p = len(lo)
    mid = 0.5 * (lo + hi)
    out = [mid]
    for j in range(p):
        for v in (lo[j], hi[j]):
            g = mid.copy()
            g[j] = v
            out.append(g)
    if 2**p <= _CORNERS:
        bits = (np.arange(2**p)[:, None] >> np.arange(p)[None, :]) & 1
    else:
        bits = np.random.default_rng(0).integers(0, 2, size=(_CORNERS, p))
    out += list(np.where(bits == 1, hi, lo))
    return np.array(out)


def _gaps(robot, q: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """The robot's ``mode_gap_point`` per row of ``q (K, m)`` / ``xi (K, P)``: distance to the fold (m), 0 past it."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return np.asarray(robot.mode_gap_point(np.ascontiguousarray(q), np.ascontiguousarray(xi)), dtype=np.float64)


def _platform_mass(robot) -> float:
    """The platform's mass (kg) from the robot's dynamic parameters (``mp`` or ``m``)."""
    names = tuple(getattr(getattr(robot, "EQUATIONS_MODULE", None), "DYN_NAMES", ()))
    for key in ("mp", "m"):
        if key in names:
            return float(np.asarray(robot.dyn_box.hi)[names.index(key)])
    return float("nan")


def tracker_limit(robot, q: np.ndarray, period: float, platform_force: float) -> dict:
    """The ``limit`` entry of a run whose final boxes hold both modes (see the module docstring).

    ``q (N, m)``: the recorded joints, ``period`` the sample time (s),
    ``platform_force`` εw (N).  Returns ``kind`` (``undecidable`` | ``missed``
    | ``unknown``), ``standoff_mm``, ``separable_mm``, ``reach``,
    ``band_ms``, ``force_needed_N``, ``passage_sample`` and a one-line ``text``.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or len(q) == 0 or not hasattr(robot, "mode_gap_point"):
        return {"kind": "unknown", "standoff_mm": None, "separable_mm": None, "reach": None, "band_ms": None,
                "force_needed_N": None, "passage_sample": None,
                "text": "no estimate of the band around the locus for this robot (no mode_gap_point) or recording"}
    lo = np.asarray(robot.params.lo, dtype=np.float64)
    hi = np.asarray(robot.params.hi, dtype=np.float64)
    mid = 0.5 * (lo + hi)
    nominal = _gaps(robot, q, np.broadcast_to(mid, (len(q), len(mid))))
    k = int(np.argmin(nominal))
    geos = _geometries(lo, hi)
    spread = _gaps(robot, np.broadcast_to(q[k], (len(geos), q.shape[1])), geos)
    standoff = 1000.0 * float(nominal[k])
    separable = 1000.0 * float(spread.max())
    reach = bool(spread.min() == 0.0)
    inside = nominal < spread.max()
    a = b = k
    while a > 0 and inside[a - 1]:
        a -= 1
    while b < len(q) - 1 and inside[b + 1]:
        b += 1
    band = (b - a + 1) * period  # s in the band around the passage
    need = _platform_mass(robot) * 8.0 * (separable / 1000.0) / (band * band) if band > 0 else float("inf")
    base = {"standoff_mm": standoff, "separable_mm": separable, "reach": reach, "band_ms": 1000.0 * band,
            "force_needed_N": need, "passage_sample": k}
    if not reach:
        kind = "missed"
        text = (f"no geometry of the box brings these joints to the Type 2 locus (closest {1000 * spread.min():.1f} mm): "
                "the other mode is kinematically impossible; the tracker missed it (try finer [tracker.geometry_branches] or more tracker.refine_passes)")
    elif need > platform_force:
        kind = "missed"
        text = (f"the platform passes the {separable:.1f} mm band around the Type 2 locus that the geometry "
                f"intervals cannot separate in {1000 * band:.0f} ms (sample {k}): the other mode would have to turn "
                f"within it, with about {need:.1f} N of unmodelled force (bound {platform_force:g} N); the data "
                "likely decide: try a lower ετ (ampt calibrate), more tracker.refine_passes or finer splits")
    else:
        kind = "undecidable"
        text = (f"the platform stays {1000 * band:.0f} ms within {separable:.1f} mm of the Type 2 locus (the band "
                f"the geometry intervals cannot separate): either mode turns there with {need:.2f} N of unmodelled "
                f"force, under the {platform_force:g} N bound; no sound method can tell a crossing from a turn-back "
                "this close to the locus with these bounds: tighter geometry intervals or a finer encoder would")
    return {"kind": kind, **base, "text": text}
