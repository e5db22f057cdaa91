"""Checks on the values and the sampling of a recording.

Each check raises a one-line :class:`~ampt_cli.errors.LogError` naming the
file, the row (as the reader numbers it: a CSV line, a Parquet row, a MAT
sample) and the column.  Thresholds:

* sample count: at least ``log.min_samples``;
* time: strictly increasing;
* period: the median sample period must be within
  ``sampling.jitter_tolerance`` (relative) of the midpoint of
  ``sampling.period``;
* jitter: every period within ``sampling.jitter_tolerance`` of the median;
* angles in ``rad`` above :data:`DEGREES_SUSPECT_RAD` (four turns) in
  absolute value look like degrees;
* joint step: ``|q[k+1] - q[k]| <=`` :data:`MAX_JOINT_STEP_RAD` (pi/2, a
  quarter turn per sample: far above any joint speed of a five-bar, so only
  unit mistakes, counter wraps and glitches trip it);
* torque saturation (a warning, not an error): ``|tau| >= (1 -``
  :data:`SATURATION_MARGIN` ``) * tau_max``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..config.schema import SamplingSettings
from ..errors import LogError

__all__ = [
    "MAX_JOINT_STEP_RAD",
    "DEGREES_SUSPECT_RAD",
    "SATURATION_MARGIN",
    "format_period",
    "check_count",
    "check_time",
    "check_period",
    "check_jitter",
    "check_angles",
    "saturation_warnings",
]

MAX_JOINT_STEP_RAD = np.pi / 2
"""Largest joint-angle change accepted between two consecutive samples (rad)."""

DEGREES_SUSPECT_RAD = 8 * np.pi
"""An angle logged in "rad" beyond four turns is taken for degrees."""

SATURATION_MARGIN = 1e-3
"""A torque within this fraction (0.1 %) of tau_max counts as saturated."""

RowLabel = Callable[[int], str]


def format_period(seconds: float) -> str:
    """``0.004`` -> ``"4 ms"``; one second and above in s."""
    if abs(seconds) < 1:
        return f"{seconds * 1e3:.4g} ms"
    return f"{seconds:.4g} s"


def check_count(n: int, min_samples: int, source: str) -> None:
    """At least ``min_samples`` samples."""
    if n < min_samples:
        raise LogError(f"{source}: only {n} samples, at least {min_samples} needed (log.min_samples)")


def check_time(t: np.ndarray, source: str, row_label: RowLabel, label: str = "time") -> None:
    """``t`` (N,) strictly increasing; names the row where it repeats or goes back."""
    with np.errstate(all="ignore"):
        bad = np.diff(t) <= 0
    if bad.any():
        i = int(np.argmax(bad)) + 1
        how = "repeats" if t[i] == t[i - 1] else "goes back"
        raise LogError(
            f"{source}: {row_label(i)}, {label}: time {how} ({t[i]:.9g} s after {t[i - 1]:.9g} s): "
            "expected strictly increasing time"
        )


def check_period(t: np.ndarray, sampling: SamplingSettings, source: str) -> float:
    """Median period of ``t`` (N,), compared with ``sampling.period``; returns it."""
    with np.errstate(all="ignore"):
        median = float(np.median(np.diff(t)))
    nominal = 0.5 * (sampling.period[0] + sampling.period[1])
    tol = sampling.jitter_tolerance
    if abs(median - nominal) > tol * nominal:
        hint = ""
        if abs(median / nominal - 1000) <= 1000 * tol:
            hint = " (is the time column in milliseconds?)"
        raise LogError(
            f"{source}: the log is sampled at {format_period(median)}, the config says "
            f"{format_period(nominal)} (sampling.period, tolerance {tol * 100:g} %){hint}"
        )
    return median


def check_jitter(t: np.ndarray, median: float, tolerance: float, source: str, row_label: RowLabel) -> None:
    """Every period of ``t`` within ``tolerance`` (relative) of ``median``."""
    with np.errstate(all="ignore"):
        dt = np.diff(t)
        bad = np.abs(dt - median) > tolerance * median
    if bad.any():
        k = int(np.argmax(bad))
        with np.errstate(all="ignore"):
            ratio = float(dt[k] / median)
        hint = ""
        if np.isfinite(ratio) and ratio > 1.5 and abs(ratio - round(ratio)) <= tolerance * round(ratio):
            missing = int(round(ratio)) - 1
            hint = f": {missing} sample{'s' if missing > 1 else ''} missing?"
        raise LogError(
            f"{source}: {row_label(k + 1)}: sample period {format_period(dt[k])} differs from the median "
            f"{format_period(median)} by more than {tolerance * 100:g} % (sampling.jitter_tolerance){hint}"
        )


def _step_hint(unit: str, counter_bits: int, reach: float) -> str:
    """Likely cause of a jump; ``reach`` is the largest |angle| of the column (rad)."""
    if unit == "rad":
        if reach > 2 * np.pi:
            return ': angles look like degrees: set log.angle_unit = "deg"'
        return ": a glitch in the log, or the wrong log.angle_unit?"
    if unit == "deg":
        return ": a glitch in the log, or angles wrapped at ±180°?"
    if counter_bits == 0:
        return ": a wrapped encoder counter? set log.counter_bits"
    return ": check encoder.counts_per_rev and log.counter_bits"


def check_angles(
    q: Sequence[np.ndarray],
    labels: Sequence[str],
    unit: str,
    counter_bits: int,
    source: str,
    row_label: RowLabel,
) -> None:
    """Joint angles (rad, each (N,)) that a five-bar can follow.

    Rejects angles beyond :data:`DEGREES_SUSPECT_RAD` when the unit is rad,
    then any step larger than :data:`MAX_JOINT_STEP_RAD` (earliest row over
    all joints), with a hint that depends on ``unit``.
    """
    for values, label in zip(q, labels):
        bad = ~np.isfinite(values)
        if bad.any():
            i = int(np.argmax(bad))
            raise LogError(f"{source}: {row_label(i)}, {label}: the angle overflows when converted to rad")
    if unit == "rad":
        for values, label in zip(q, labels):
            big = np.abs(values) > DEGREES_SUSPECT_RAD
            if big.any():
                i = int(np.argmax(big))
                raise LogError(
                    f"{source}: {row_label(i)}, {label}: angle {values[i]:.6g} rad is more than four turns: "
                    'angles look like degrees: set log.angle_unit = "deg"'
                )
    worst: tuple[int, int] | None = None
    for order, values in enumerate(q):
        with np.errstate(invalid="ignore", over="ignore"):
            jump = np.abs(np.diff(values)) > MAX_JOINT_STEP_RAD
        if jump.any():
            k = int(np.argmax(jump))
            if worst is None or (k, order) < worst:
                worst = (k, order)
    if worst is not None:
        k, order = worst
        values = q[order]
        reach = float(np.max(np.abs(values)))
        raise LogError(
            f"{source}: {row_label(k + 1)}, {labels[order]}: the joint angle jumps by "
            f"{abs(values[k + 1] - values[k]):.4g} rad in one sample (more than MAX_JOINT_STEP_RAD = π/2)"
            f"{_step_hint(unit, counter_bits, reach)}"
        )


def saturation_warnings(
    tau: Sequence[np.ndarray], names: Sequence[str], tau_max: float | None
) -> list[str]:
    """Warnings for torques at ``tau_max`` (N·m) within :data:`SATURATION_MARGIN`."""
    if tau_max is None or not np.isfinite(tau_max) or tau_max <= 0:
        return []
    out = []
    for values, name in zip(tau, names):
        n = int(np.count_nonzero(np.abs(values) >= (1 - SATURATION_MARGIN) * tau_max))
        if n:
            out.append(
                f"torque {name} saturated at ±{tau_max:g} N·m in {n} sample{'s' if n > 1 else ''}: "
                "the dynamic bound is unreliable there"
            )
    return out
