"""Typed configuration objects (what a validated TOML file becomes).

Every quantity a user sets lives here.  Intervals are kept as ``(lo, hi)``
float pairs that already *enclose* the decimal text of the file (see
``ampt_cli.interval.constants.enclose_decimal``); point values that feed
interval computations (dynamic parameters, tau_max, sample time) are kept the
same way, so the tracker never uses the nearest double of ``0.118`` as if it
were exact.  The layout of the TOML file is documented in
``docs/configuration.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Bounds",
    "RobotSettings",
    "EncoderSettings",
    "SamplingSettings",
    "UncertaintySettings",
    "InitialSettings",
    "TrackerSettings",
    "LogSettings",
    "BaselineSettings",
    "StreamSettings",
    "Config",
]

Bounds = tuple[float, float]
"""An enclosure ``(lo, hi)`` with ``lo <= hi`` (outward-rounded from the text)."""


@dataclass(frozen=True)
class RobotSettings:
    """``[robot]``: which model and its parameters.

    ``geometry`` maps parameter names of the model (five-bar: l11, l21, l12,
    l22, d, delta1, delta2) to their interval (Table I).  ``nominal`` maps the
    same names to the enclosure of the nominal value (Table I, brackets).
    ``dynamics`` maps the identified dynamic parameters (five-bar: zz1, zz2,
    mp, fs1, fs2, off1, off2; Table II) to enclosures.  ``working_modes``
    are the leg working modes (one sign per leg) used by point inverse
    kinematics.
    """

    kind: str
    geometry: dict[str, Bounds]
    nominal: dict[str, Bounds]
    dynamics: dict[str, Bounds]
    tau_max: Bounds
    working_modes: tuple[int, ...]


@dataclass(frozen=True)
class EncoderSettings:
    """``[encoder]``: resolution and how the acquisition reads it.

    ``reading``: ``"pm1"`` (paper: true angle within +/- one count),
    ``"floor"`` (truncating incremental encoder: true angle in
    [q, q + one count]) or ``"round"`` (+/- half a count).  A robot with
    revolute actuated joints gives ``counts_per_rev`` (one count is 2π /
    counts_per_rev rad), one with prismatic joints ``counts_per_m`` (one
    count is 1 / counts_per_m m); the other is 0.
    """

    counts_per_rev: int = 0
    reading: str = "pm1"
    counts_per_m: int = 0


@dataclass(frozen=True)
class SamplingSettings:
    """``[sampling]``: nominal sample period ts (s), accepted jitter, longest gap.

    ``max_gap`` is the longest sample interval accepted, in periods: 1 accepts
    no dropped sample, 3 accepts isolated gaps of up to two missing samples
    (their steps get wider joint domains, see ``ampt_cli.joints.gaps``).
    """

    period: Bounds
    jitter_tolerance: float = 0.05  # relative to the period
    max_gap: int = 1  # periods


@dataclass(frozen=True)
class UncertaintySettings:
    """``[uncertainty]``: actuator bound (% of tau_max), platform force (N) and moment (N·m).

    ``platform_moment`` bounds the unmodelled moment on a platform that
    rotates (a pose with an orientation, e.g. the 3-RPR's φ); a robot whose
    pose has no orientation ignores it.
    """

    torque_percent: float
    platform_force: Bounds = (0.5, 0.5)
    torque_window: int = 1  # logged samples taken on each side of a step
    platform_moment: Bounds = (0.0, 0.0)


@dataclass(frozen=True)
class InitialSettings:
    """``[initial]``: initial pose box (m) and velocity box (m/s)."""

    pose: tuple[Bounds, ...]
    velocity: tuple[Bounds, ...]


@dataclass(frozen=True)
class TrackerSettings:
    """``[tracker]``: Algorithm 1 settings, verdict widths, sub-paving."""

    kmax: int = 10
    delta: float = 1.1
    epsilon: float = 1e-10
    success_width: float = 0.005
    diverged_width: float = 0.05
    decimation: int = 1
    pose_split: tuple[int, ...] = (4, 4)
    param_split: dict[str, int] = field(default_factory=lambda: {"delta1": 2, "delta2": 2})
    newton_iterations: int = 3
    # set tracking (tracker/union.py): a union of at most max_boxes boxes per run
    max_boxes: int = 16
    split_width: float = 0.01  # m, normalised width above which a box is bisected
    split_horizon: float = 0.01  # s, a velocity width counts as width * horizon
    split_passes: int = 2  # bisection passes per step
    retry_depth: int = 2  # bisections of a box whose step cannot be proved
    absorb: float = 0.1  # a box sticking out of another of its mode by at most this share of its widths merges
    # the parameter sub-paving of each box of a union (param_split is the one-box tracker's)
    union_param_split: dict[str, int] = field(default_factory=dict)
    # geometry branches of set tracking: parts per parameter; each part of the geometry box is a branch
    # that its boxes keep for the whole run (the geometry is constant over a run)
    geometry_branches: dict[str, int] = field(default_factory=dict)
    # runs that end with both modes consistent are tracked again from the first sample with every
    # geometry-branch count doubled (and max_boxes scaled alike), at most this many times (tracker/refine.py)
    refine_passes: int = 0


@dataclass(frozen=True)
class LogSettings:
    """``[log]``: column names and units of the user's recordings.

    ``angle_unit`` is ``"rad"``, ``"deg"`` or ``"counts"``; ``torque_unit``
    is ``"N*m"`` (for revolute joints; prismatic joints: ``length_unit`` is
    ``"m"``, ``"mm"`` or ``"counts"`` and the actuator efforts are forces,
    ``torque_unit`` ``"N"``).  ``counter_bits`` (for counts) is the width of the
    acquisition board's counter, used to unwrap wrapped counts (0: none).
    ``header``: a CSV log starts with a row of column names (``False``:
    columns are taken by position, time then joints then torques).
    ``mat_var``: the MAT variable holding the log (``None``: found by shape).
    ``yout_columns``: names of the columns of a Simulink ``yout`` array
    (``None``: in the order joints then torques).  ``max_joint_speed``
    (rad/s): a joint moving faster between two samples is a glitch, a
    counter reset or a wrap, and the log is refused.
    """

    time: str = "time"
    joints: tuple[str, ...] = ("q1", "q2")
    torques: tuple[str, ...] = ("tau1", "tau2")
    angle_unit: str = "rad"
    torque_unit: str = "N*m"
    counter_bits: int = 0
    min_samples: int = 10
    header: bool = True
    mat_var: str | None = None
    yout_columns: tuple[str, ...] | None = None
    max_joint_speed: float = 50.0  # rad/s (prismatic joints: m/s, default 5, config.validate.MAX_LINEAR_SPEED)
    # prismatic actuated joints (e.g. the 3-RPR's legs): "m", "mm" or "counts"; angle_unit is then unused
    length_unit: str = "m"
    # what the joints are (from the robot kind, not a key of the file): "revolute" or "prismatic"
    joint_kind: str = "revolute"


@dataclass(frozen=True)
class BaselineSettings:
    """``[baselines]``: the bounds the baseline trackers assume (``ampt compare``,
    ``ampt track --method``).

    ``vmax`` (m/s) bounds each pose-velocity component for Merlet's tracker
    (the paper's eq. 2), ``amax`` (m/s²) each pose-acceleration component for
    the acceleration-bound tracker (eqs. 3-4).  Enclosures of the decimal
    text; the trackers use the upper bound.
    """

    vmax: Bounds = (1.5, 1.5)
    amax: Bounds = (60.0, 60.0)


@dataclass(frozen=True)
class StreamSettings:
    """``[stream]``: the inputs of ``ampt stream`` (docs/stream.md).

    A UDP datagram holds one sample: the values named by ``fields`` (``[log]``
    column names; empty: time, the joints, the torques), each a
    ``value_type`` number in ``byte_order``.  ``idle`` (s) ends a ``--follow``
    or ``--udp`` stream that has received nothing for that long.
    """

    fields: tuple[str, ...] = ()
    value_type: str = "float64"
    byte_order: str = "little"
    idle: float = 5.0


@dataclass(frozen=True)
class Config:
    """A whole validated configuration (main file merged with an overlay)."""

    source: str
    robot: RobotSettings
    encoder: EncoderSettings
    sampling: SamplingSettings
    uncertainty: UncertaintySettings
    initial: InitialSettings
    tracker: TrackerSettings
    log: LogSettings
    meta: dict[str, Any] = field(default_factory=dict)
    simulator: dict[str, Any] = field(default_factory=dict)  # validated by ampt_cli.simulate
    raw_hash: str = ""  # sha256 of the merged raw tables (for summary.json)
    baselines: BaselineSettings = field(default_factory=BaselineSettings)
    stream: StreamSettings = field(default_factory=StreamSettings)
    # implausible values that do not stop a run (one line each, file first);
    # printed on stderr by the CLI and kept in summary.json "warnings"
    warnings: tuple[str, ...] = ()
    # key path -> the file its value came from (main file, overlay, "command line")
    origins: dict[tuple[str, ...], str] = field(default_factory=dict, repr=False, compare=False)

    def origin(self, *path: str) -> str:
        """The file the value at ``path`` came from (``origin("initial", "pose")``).

        The deepest recorded prefix wins; a key never set anywhere (a default)
        belongs to the main file, the first of ``source``.
        """
        for n in range(len(path), 0, -1):
            if tuple(path[:n]) in self.origins:
                return self.origins[tuple(path[:n])]
        return self.source.split(" + ")[0]
