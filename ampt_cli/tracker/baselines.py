"""Interval baselines of the tracker: the velocity bound of Merlet and the
acceleration bound (the paper's eqs. 2-4), as step functions.

Both keep step 2 of the tracker (sub-paving contraction with the loop
closure for [q]_k and FKM1 for [q̇]_k, ``contraction.contract_cells``) and
replace step 1, Algorithm 1 on the dynamic model, by a crude box built from
a bound the user must supply:

``vmax`` (eq. 2)
    [x]_k^C = [x]_{k-1} + h·[-vmax, vmax]  (componentwise bound on ẋ).
    The method carries no velocity: its velocity box is the hypothesis
    itself, [-vmax, vmax]^n, contracted by FKM1 at t_k (reported, never
    used for the next prediction).
``amax`` (eqs. 3-4)
    [ẋ]_k^C = [ẋ]_{k-1} + h·[-amax, amax],
    [x]_k^C = [x]_{k-1} + h·[ẋ]_{k-1} + (h²/2)·[-amax, amax].
    The pose box is Taylor's formula with the integral remainder
    ∫_0^h (h - s) ẍ(s) ds ∈ (h²/2)[-amax, amax], which is sound (the paper's
    eq. 4, [x]_{k-1} + h [ẋ]_k^C, is sound too but twice as wide in the amax
    term); h is the step's own interval (time stamps, outward rounding).

Whole-step boxes (``StepResult.x_whole``/``v_whole``): the hull of the box
at t_{k-1} and the crude box at t_k.  It encloses every instant of the step:
componentwise, x0 + t·v0 ± amax t²/2 is convex (upper bound) or concave
(lower bound) in t, so its extremes over [0, t_k - t_{k-1}] are at the ends;
for vmax and for the velocity the bounds are affine in t.

Sound only when the bound holds: with an underestimated vmax or amax the
boxes may lose the true pose without any sign of it (the paper's Section I).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ampt_cli.interval import Interval, hull, mul, scale, sqr
from ampt_cli.robots.base import RobotModel
from ampt_cli.tracker.step import StepInput, StepResult, contract_step

__all__ = [
    "METHODS", "INTERVAL_METHODS", "vmax_crude", "amax_crude", "vmax_step", "amax_step", "baseline_stepper",
    "check_bound",
]

METHODS = ("dynamics", "vmax", "amax", "newton")
"""Every tracking method, the paper's first: ``ampt track --method``, ``ampt compare``."""
INTERVAL_METHODS = ("dynamics", "vmax", "amax")
"""The methods that go through ``track_batch`` and can certify a mode."""


def check_bound(value: float, what: str) -> float:
    """``value`` as a float if it is a finite bound > 0, else ``ValueError``."""
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{what} must be a finite bound > 0 (got {value!r})")
    return v


def _symmetric(bound: float, shape) -> Interval:
    return Interval._unsafe(np.full(shape, -bound), np.full(shape, bound))


def _finish(robot, params, inp, options, x_whole, v_whole, x_pred, v_pred) -> StepResult:
    """Step 2 (eqs. 29-32) on the crude boxes, as ``generic_step`` does on its own."""
    b = x_pred.shape[0]
    crude = SimpleNamespace(
        x_whole=x_whole,
        v_whole=v_whole,
        x_end=x_pred,
        v_end=v_pred,
        proved=np.ones(b, dtype=bool),  # the crude box needs no proof: it holds by hypothesis
        empty=np.zeros(b, dtype=bool),
        iterations=np.zeros(b, dtype=np.int64),
    )
    return contract_step(robot, params, inp, options, crude)


def vmax_crude(x: Interval, h: Interval, vmax: float):
    """Crude boxes of eq. (2) for B runs.

    Parameters
    ----------
    x : Interval (B, n), pose box at t_{k-1}.
    h : Interval (B,), step length.
    vmax : float, bound on each |ẋ_i| (m/s).

    Returns
    -------
    x_whole, v_whole, x_end, v_end : Interval (B, n)
        The whole step, then t_k: x_end = x + h·[-vmax, vmax] (which
        contains x, so x_whole = x_end); v = [-vmax, vmax]^n throughout.
    """
    vbox = _symmetric(check_bound(vmax, "vmax"), x.shape)
    x_end = x + mul(h[:, None], vbox)
    return hull(x, x_end), vbox, x_end, vbox


def amax_crude(x: Interval, v: Interval, h: Interval, amax: float):
    """Crude boxes of eqs. (3)-(4), made sound, for B runs.

    Parameters
    ----------
    x, v : Interval (B, n), pose and velocity boxes at t_{k-1}.
    h : Interval (B,), step length.
    amax : float, bound on each |ẍ_i| (m/s²).

    Returns
    -------
    x_whole, v_whole, x_end, v_end : Interval (B, n)
        v_end = v + h·[-amax, amax], x_end = x + h·v + (h²/2)·[-amax, amax];
        the whole-step boxes are the hulls of the boxes at t_{k-1} and t_k.
    """
    abox = _symmetric(check_bound(amax, "amax"), x.shape)
    hc = h[:, None]  # (B, 1)
    v_end = v + mul(hc, abox)
    x_end = x + mul(hc, v) + mul(scale(sqr(hc), 0.5), abox)
    return hull(x, x_end), hull(v, v_end), x_end, v_end


def vmax_step(robot: RobotModel, params: Interval, inp: StepInput, options) -> StepResult:
    """Merlet's tracker, eq. (2): [x]_{k-1} + h·[-vmax, vmax], then contraction.

    Parameters
    ----------
    inp : StepInput
        Boxes at t_{k-1} for B runs (``x``: (B, n); ``v`` is not used) and
        the step's domains.
    options : TrackOptions
        ``vmax`` (m/s) and the contraction settings.
    """
    boxes = vmax_crude(inp.x, inp.h, options.vmax)
    return _finish(robot, params, inp, options, *boxes)


def amax_step(robot: RobotModel, params: Interval, inp: StepInput, options) -> StepResult:
    """The acceleration-bound tracker, eqs. (3)-(4) made sound, then contraction
    of the pose (LCE for [q]_k) and the velocity (FKM1 for [q̇]_k).

    Parameters
    ----------
    inp : StepInput
        ``x``, ``v``: (B, n) boxes at t_{k-1}, and the step's domains.
    options : TrackOptions
        ``amax`` (m/s²) and the contraction settings.
    """
    boxes = amax_crude(inp.x, inp.v, inp.h, options.amax)
    return _finish(robot, params, inp, options, *boxes)


_STEPS = {"vmax": vmax_step, "amax": amax_step}


def baseline_stepper(robot: RobotModel, options):
    """The step function ``(params, inp, options) -> StepResult`` of ``options.method``."""
    try:
        step = _STEPS[options.method]
    except KeyError:
        raise ValueError(
            f"no interval step for method {options.method!r} (expected one of: {', '.join(_STEPS)})"
        ) from None
    return lambda params, inp, opts: step(robot, params, inp, opts)
