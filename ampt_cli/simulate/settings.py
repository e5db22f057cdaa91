"""The ``[simulator]`` table: defaults, validation, typed settings.

``Config.simulator`` is the raw table (floats as :class:`decimal.Decimal`,
as the loader reads them).  :func:`simulator_settings` checks every key and
raises :class:`ampt_cli.errors.ConfigError` as
``<file>: simulator.<key>: <what is wrong> (expected <what>)``.
Every key and its default is described in docs/simulator.md.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any

from ampt_cli.errors import ConfigError
from ampt_cli.robots.fivebar.point import XI_NAMES

__all__ = ["KINDS", "FORMATS", "QUANTIZATIONS", "SimSettings", "simulator_settings"]

KINDS = ("crossing", "bounce", "inside", "cross-back")
FORMATS = ("csv", "parquet")  # log formats the simulator writes
QUANTIZATIONS = ("floor", "round")


@dataclass(frozen=True)
class SimSettings:
    """Validated ``[simulator]`` settings (SI units); see docs/simulator.md."""

    # integration and control
    integrator_step: float = 0.0005  # s, RK4 step (<= 0.5 ms, divides control_period)
    control_period: float = 0.001  # s, controller rate (divides the log period)
    # the true robot
    geometry_spread: float = 0.9  # fraction of the distance from nominal to the Table I bound
    true_geometry: dict[str, float] = field(default_factory=dict)  # explicit true values
    dynamics_spread: float = 0.0  # relative spread of the true zz, mp, fs, off
    viscous: tuple[float, float] = (0.01, 0.02)  # N*m*s/rad, motor viscous friction (drawn)
    distal_mass: tuple[float, float] = (0.040, 0.045)  # kg per distal link (drawn)
    distal_com: float = 0.5  # centre of mass along the distal link, 0 elbow .. 1 platform
    distal_lumped: float = 0.5  # share of each distal mass already in the identified mp and ZZ
    coulomb_omega: float = 0.001  # rad/s, Fs*tanh(qd/omega) for the true dry friction
    passive_damping: float = 0.0  # N*m*s/rad, at elbows and platform joint
    torque_noise: float = 0.0  # N*m, std of the applied-minus-commanded torque
    quantization: str = "floor"
    # controller
    kp: float = 3600.0  # 1/s^2
    kd: float = 120.0  # 1/s
    dls_damping: float = 0.05  # relative damping of the least-squares torque solve
    friction_comp_omega: float = 0.05  # rad/s, tanh width of the friction compensation
    # trajectories
    a_max: float = 30.0  # m/s^2, peak desired acceleration
    cruise_length: float = 0.01  # m, zero-acceleration window around a crossing
    rest_before: float = 0.1  # s
    rest_after: float = 0.15  # s
    turn_pause: float = 0.02  # s, stop between the two halves of bounce / cross-back
    turn_length: float = 0.03  # m, arc length of the turn a grazing crossing takes on the far side
    clearance: float = 0.3  # |sin| of the distal angle required at start and end (and Type 1)
    crossing_point: tuple[float, float] = (0.0, 0.0844)  # m, snapped onto the nominal locus
    homing_pose: tuple[float, float] = (0.09, 0.068)  # m, defines the start side
    bounce_offset: float = 0.002  # m, distance (along the normal) of a bounce's turn point before the locus
    bounce_brake: float = 0.5  # peak braking of a bounce, fraction of a_max
    bounce_slow_speed: float = 0.05  # m/s, creep speed of a bounce's last approach
    bounce_slow_length: float = 0.003  # m, distance over which a bounce stops from the creep speed
    inside_offset: float = 0.025  # m, inside move: distance of its line from the locus
    # overlay
    initial_pose_halfwidth: float = 0.005  # m
    initial_velocity_halfwidth: float = 0.1  # m/s

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        for k, v in out.items():
            if isinstance(v, tuple):
                out[k] = list(v)
        return out


_NUMBER_KEYS = {
    "integrator_step": (0.0, True),
    "control_period": (0.0, True),
    "geometry_spread": (0.0, False),
    "dynamics_spread": (0.0, False),
    "distal_com": (0.0, False),
    "distal_lumped": (0.0, False),
    "coulomb_omega": (0.0, True),
    "passive_damping": (0.0, False),
    "torque_noise": (0.0, False),
    "kp": (0.0, False),
    "kd": (0.0, False),
    "dls_damping": (0.0, False),
    "friction_comp_omega": (0.0, True),
    "a_max": (0.0, True),
    "cruise_length": (0.0, False),
    "rest_before": (0.0, False),
    "rest_after": (0.0, False),
    "turn_pause": (0.0, False),
    "turn_length": (0.0, True),
    "clearance": (0.0, False),
    "bounce_offset": (None, False),
    "bounce_brake": (0.0, True),
    "bounce_slow_speed": (0.0, True),
    "bounce_slow_length": (0.0, True),
    "inside_offset": (0.0, True),
    "initial_pose_halfwidth": (0.0, True),
    "initial_velocity_halfwidth": (0.0, False),
}
_RANGE_KEYS = ("viscous", "distal_mass")  # [lo, hi] drawn per motor / leg, or one number
_POINT_KEYS = ("crossing_point", "homing_pose")
_FRACTIONS = ("geometry_spread", "distal_com", "distal_lumped", "clearance", "bounce_brake")
_KNOWN = tuple(f.name for f in dataclasses.fields(SimSettings))


class _Checker:
    def __init__(self, source: str):
        self.source = source or "configuration"

    def fail(self, key: str, what: str, expected: str) -> None:
        raise ConfigError(f"{self.source}: simulator.{key}: {what} (expected {expected})")

    def number(self, key: str, value: Any, low: float | None = None, strict: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float, Decimal)):
            self.fail(key, f"wrong type: got {_type_name(value)}", "a number")
        v = float(value)
        if v != v or v in (float("inf"), float("-inf")):
            self.fail(key, f"{value} is not finite", "a finite number")
        if low is not None and (v <= low if strict else v < low):
            self.fail(key, f"{value} is too small", f"a number {'>' if strict else '>='} {low:g}")
        return v


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, (float, Decimal)):
        return "float"
    if isinstance(value, str):
        return f"string {value!r}" if len(value) <= 30 else "string"
    if isinstance(value, Mapping):
        return "table"
    if isinstance(value, (list, tuple)):
        return "array"
    return type(value).__name__


def simulator_settings(config_or_table: Any, source: str | None = None) -> SimSettings:
    """Validate the raw ``[simulator]`` table into :class:`SimSettings`.

    Parameters
    ----------
    config_or_table : Config or mapping
        A :class:`~ampt_cli.config.schema.Config` (its ``simulator`` table is
        used and its ``source`` names the file) or the raw table itself.
    source : str, optional
        File label for the messages (default: ``Config.source``).

    Raises
    ------
    ConfigError
        Unknown key, wrong type or value out of range, naming ``simulator.<key>``.
    """
    if isinstance(config_or_table, Mapping):
        table = config_or_table
    else:
        table = getattr(config_or_table, "simulator", None) or {}
        source = source or getattr(config_or_table, "source", "")
    ck = _Checker(source or "")
    if not isinstance(table, Mapping):
        raise ConfigError(f"{ck.source}: simulator: wrong type: got {_type_name(table)} (expected a [simulator] table)")
    values: dict[str, Any] = {}
    for key, value in table.items():
        if key not in _KNOWN:
            ck.fail(key, "unknown key", "one of: " + ", ".join(_KNOWN))
        if key in _NUMBER_KEYS:
            low, strict = _NUMBER_KEYS[key]
            v = ck.number(key, value, low, strict)
            if key in _FRACTIONS and v > 1.0:
                ck.fail(key, f"{value} is too large", "a number between 0 and 1")
            values[key] = v
        elif key in _RANGE_KEYS:
            if isinstance(value, list):
                if len(value) != 2:
                    ck.fail(key, f"array of {len(value)} values", "[lo, hi] or one number")
                lo = ck.number(f"{key}[0]", value[0], 0.0)
                hi = ck.number(f"{key}[1]", value[1], 0.0)
                if lo > hi:
                    ck.fail(key, f"lower bound {value[0]} above upper bound {value[1]}", "[lo, hi] with lo <= hi")
                values[key] = (lo, hi)
            else:
                v = ck.number(key, value, 0.0)
                values[key] = (v, v)
        elif key in _POINT_KEYS:
            if not isinstance(value, list):
                ck.fail(key, f"wrong type: got {_type_name(value)}", "[x, y] in m")
            if len(value) != 2:
                ck.fail(key, f"array of {len(value)} values", "[x, y] in m")
            values[key] = (ck.number(f"{key}[0]", value[0]), ck.number(f"{key}[1]", value[1]))
        elif key == "quantization":
            if not isinstance(value, str):
                ck.fail(key, f"wrong type: got {_type_name(value)}", "a string: " + " or ".join(QUANTIZATIONS))
            if value not in QUANTIZATIONS:
                ck.fail(key, f"unknown quantization {value!r}", "one of: " + ", ".join(QUANTIZATIONS))
            values[key] = value
        elif key == "true_geometry":
            values[key] = true_geometry(ck, key, value, XI_NAMES)
    s = SimSettings(**values)
    check_integrator(ck, s.integrator_step, s.control_period)
    return s


def true_geometry(ck: "_Checker", key: str, value: Any, names: tuple[str, ...]) -> dict[str, float]:
    """``[simulator] true_geometry``: a table of the robot's parameter ``names`` (every robot's simulator)."""
    if not isinstance(value, Mapping):
        ck.fail(key, f"wrong type: got {_type_name(value)}", "a table of " + ", ".join(names))
    geo = {}
    for name, v in value.items():
        if name not in names:
            ck.fail(f"{key}.{name}", "unknown key", "one of: " + ", ".join(names))
        geo[name] = ck.number(f"{key}.{name}", v)
    return geo


def check_integrator(ck: "_Checker", step: float, control_period: float) -> None:
    """The integrator step: at most 0.5 ms, and an integer number of them per control period."""
    if step > 0.0005 * (1 + 1e-12):
        ck.fail("integrator_step", f"{step:g} is too large", "a step <= 0.0005 s")
    ratio = control_period / step
    if abs(ratio - round(ratio)) > 1e-9 * ratio:
        ck.fail("integrator_step", f"{step:g} s does not divide control_period {control_period:g} s",
                "an integer number of steps per control period")
