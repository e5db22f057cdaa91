"""What the 3-RPR simulator needs, as one explicit object (:class:`Rpr3Setup`).

The configuration loader does not know the 3-RPR yet, so the simulator
takes its inputs from a plain parameter object, built either from the
parsed tables of ``configs/3rpr.toml`` (:func:`setup_from_tables`) or from a
loaded :class:`~ampt_cli.config.schema.Config` (:func:`setup_from_config`,
the one-line connection for ``ampt simulate --config configs/3rpr.toml``).
The ``[simulator]`` table is validated into :class:`Rpr3SimSettings`; every
key and its default is described in docs/simulator.md ("3-RPR").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any

import numpy as np

from ampt_cli.errors import ConfigError
from ampt_cli.robots.rpr3.point import DYN_NAMES, XI_NAMES
from ampt_cli.simulate.settings import QUANTIZATIONS, _Checker, _type_name, check_integrator, true_geometry

__all__ = ["Rpr3SimSettings", "Rpr3Setup", "rpr3_settings", "setup_from_tables", "setup_from_config",
           "RPR3_KIND"]

RPR3_KIND = "3rpr"


@dataclass(frozen=True)
class Rpr3SimSettings:
    """Validated ``[simulator]`` settings of the 3-RPR (SI units); see docs/simulator.md."""

    # integration and control
    integrator_step: float = 0.0005  # s, RK4 step (<= 0.5 ms, divides control_period)
    control_period: float = 0.001  # s, controller rate (divides the log period)
    # the true robot
    geometry_spread: float = 0.9  # fraction of the distance from nominal to the interval bound
    true_geometry: dict[str, float] = field(default_factory=dict)  # explicit true values by name
    dynamics_spread: float = 0.0  # relative spread of the true m, izz, ma, fs, off
    viscous: tuple[float, float] = (1.0, 2.0)  # N*s/m, actuator viscous friction (drawn per leg)
    coulomb_velocity: float = 0.0001  # m/s, Fs*tanh(rho_dot/v0) for the true dry friction
    rod_mass: tuple[float, float] = (0.02, 0.03)  # kg, share of ma that rotates with the leg (drawn): carbon tube rods
    rod_length: float = 0.32  # m, rod from B_i backwards; centre of mass at its middle
    housing_inertia: tuple[float, float] = (0.5e-4, 0.8e-4)  # kg*m^2, guide + motor about A_i (drawn)
    force_noise: float = 0.0  # N, std of the applied-minus-commanded force
    quantization: str = "floor"
    # controller
    kp: float = 3600.0  # 1/s^2
    kd: float = 120.0  # 1/s
    dls_damping: float = 0.05  # relative damping of the least-squares force solve
    friction_comp_velocity: float = 0.005  # m/s, tanh width of the friction compensation
    # trajectories (fixed orientation phi_s, paths in the (x, y) plane)
    a_max: float = 10.0  # m/s^2, peak desired acceleration
    cruise_length: float = 0.01  # m, zero-acceleration window around a crossing
    rest_before: float = 0.1  # s
    rest_after: float = 0.15  # s
    turn_pause: float = 0.02  # s, stop between the halves of bounce / cross-back
    clearance: float = 0.15  # |normalised det A| required at the start and end poses
    stroke: tuple[float, float] = (0.06, 0.28)  # m, leg lengths the desired paths must stay within
    crossing_point: tuple[float, float, float] = (0.0, -0.03, -0.785398)  # m, m, rad (x snapped onto the locus)
    homing_pose: tuple[float, float, float] = (0.06, 0.03, -0.785398)  # m, m, rad; its aspect is the start side
    bounce_offset: float = 0.005  # m, along the normal: bounce turn point before the locus (|normalised det A| ~ 0.035)
    bounce_brake: float = 0.5  # peak braking of a bounce, fraction of a_max
    bounce_slow_speed: float = 0.05  # m/s, creep speed of a bounce's last approach
    bounce_slow_length: float = 0.003  # m, distance over which a bounce stops from the creep speed
    inside_offset: float = 0.03  # m, inside move: distance of its line from the locus (start side)
    inside_length: float = 0.05  # m, inside move: length of the path
    # overlay
    initial_pose_halfwidth: float = 0.005  # m, x and y
    initial_angle_halfwidth: float = 0.05  # rad, phi (5 mm at the platform radius 0.105 m)
    initial_velocity_halfwidth: float = 0.1  # m/s, vx and vy
    initial_rate_halfwidth: float = 1.0  # rad/s, phi rate (0.1 m/s at the platform radius)

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        for k, v in out.items():
            if isinstance(v, tuple):
                out[k] = list(v)
        return out


_NUMBER_KEYS = {  # key: (low, strict)
    "integrator_step": (0.0, True), "control_period": (0.0, True), "geometry_spread": (0.0, False),
    "dynamics_spread": (0.0, False), "coulomb_velocity": (0.0, True), "rod_length": (0.0, True),
    "force_noise": (0.0, False), "kp": (0.0, False), "kd": (0.0, False), "dls_damping": (0.0, False),
    "friction_comp_velocity": (0.0, True), "a_max": (0.0, True), "cruise_length": (0.0, False),
    "rest_before": (0.0, False), "rest_after": (0.0, False), "turn_pause": (0.0, False),
    "clearance": (0.0, False), "bounce_offset": (None, False), "bounce_brake": (0.0, True),
    "bounce_slow_speed": (0.0, True), "bounce_slow_length": (0.0, True), "inside_offset": (0.0, True),
    "inside_length": (0.0, True), "initial_pose_halfwidth": (0.0, True), "initial_angle_halfwidth": (0.0, True),
    "initial_velocity_halfwidth": (0.0, False), "initial_rate_halfwidth": (0.0, False),
}
_RANGE_KEYS = ("viscous", "rod_mass", "housing_inertia", "stroke")  # [lo, hi] or one number
_POSE_KEYS = ("crossing_point", "homing_pose")
_FRACTIONS = ("geometry_spread", "clearance", "bounce_brake")
_KNOWN = tuple(f.name for f in dataclasses.fields(Rpr3SimSettings))


def rpr3_settings(table: Mapping[str, Any] | None, source: str = "") -> Rpr3SimSettings:
    """Validate a raw 3-RPR ``[simulator]`` table (floats may be ``Decimal``).

    Raises
    ------
    ConfigError
        Unknown key, wrong type or value out of range, naming ``simulator.<key>``.
    """
    ck = _Checker(source)
    table = {} if table is None else table
    if not isinstance(table, Mapping):
        raise ConfigError(f"{ck.source}: simulator: wrong type: got {_type_name(table)} (expected a [simulator] table)")
    values: dict[str, Any] = {}
    for key, value in table.items():
        if key not in _KNOWN:
            ck.fail(key, "unknown key", "one of: " + ", ".join(_KNOWN))
        if key in _NUMBER_KEYS:
            v = ck.number(key, value, *_NUMBER_KEYS[key])
            if key in _FRACTIONS and v > 1.0:
                ck.fail(key, f"{value} is too large", "a number between 0 and 1")
            values[key] = v
        elif key in _RANGE_KEYS:
            if isinstance(value, list):
                if len(value) != 2:
                    ck.fail(key, f"array of {len(value)} values", "[lo, hi] or one number")
                lo, hi = ck.number(f"{key}[0]", value[0], 0.0), ck.number(f"{key}[1]", value[1], 0.0)
                if lo > hi:
                    ck.fail(key, f"lower bound {value[0]} above upper bound {value[1]}", "[lo, hi] with lo <= hi")
                values[key] = (lo, hi)
            else:
                v = ck.number(key, value, 0.0)
                values[key] = (v, v)
        elif key in _POSE_KEYS:
            if not isinstance(value, list) or len(value) != 3:
                what = f"wrong type: got {_type_name(value)}" if not isinstance(value, list) else f"array of {len(value)} values"
                ck.fail(key, what, "[x, y, phi] in m, m, rad")
            values[key] = tuple(ck.number(f"{key}[{i}]", value[i]) for i in range(3))
        elif key == "quantization":
            if not isinstance(value, str) or value not in QUANTIZATIONS:
                ck.fail(key, f"got {value!r}", "one of: " + ", ".join(QUANTIZATIONS))
            values[key] = value
        elif key == "true_geometry":
            values[key] = true_geometry(ck, key, value, XI_NAMES)
    s = Rpr3SimSettings(**values)
    check_integrator(ck, s.integrator_step, s.control_period)
    return s


@dataclass(frozen=True)
class Rpr3Setup:
    """Everything a 3-RPR simulation needs (SI units).

    Attributes
    ----------
    source : str
        Label of the configuration, for messages.
    geometry : (15, 2) ndarray
        Intervals of ξ (XI_NAMES order): the true geometry is drawn inside.
    nominal : (15,) ndarray
        Nominal ξ: what the controller and the planner know.
    dynamics : (11,) ndarray
        Identified dynamic parameters (DYN_NAMES order).
    f_max : float
        Actuator force limit (N) (``[robot] tau_max``).
    counts_per_m : int
        Linear encoder counts per metre of leg travel.
    reading : str
        ``[encoder] reading`` (how the tracker reads a count; recorded only).
    period : float
        Log sampling period ts (s).
    log_time, log_joints, log_forces : str, tuple of str
        Column names of the log.
    length_unit : str
        ``[log] length_unit`` of the configuration; the simulator writes m.
    settings : Rpr3SimSettings
    """

    source: str
    geometry: np.ndarray
    nominal: np.ndarray
    dynamics: np.ndarray
    f_max: float
    counts_per_m: int
    reading: str
    period: float
    log_time: str = "time"
    log_joints: tuple[str, ...] = ("rho1", "rho2", "rho3")
    log_forces: tuple[str, ...] = ("f1", "f2", "f3")
    length_unit: str = "m"
    settings: Rpr3SimSettings = field(default_factory=Rpr3SimSettings)

    def replace_settings(self, **changes: Any) -> "Rpr3Setup":
        """A copy with some simulator settings changed (validated values, SI)."""
        return dataclasses.replace(self, settings=dataclasses.replace(self.settings, **changes))


def _fail(source: str, key: str, what: str, expected: str) -> ConfigError:
    return ConfigError(f"{source or 'configuration'}: {key}: {what} (expected {expected})")


def _num(source: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, Decimal)):
        raise _fail(source, key, f"wrong type: got {_type_name(value)}", "a number")
    v = float(value)
    if not np.isfinite(v):
        raise _fail(source, key, f"{value} is not finite", "a finite number")
    return v


def _mid(b) -> float:
    return 0.5 * (float(b[0]) + float(b[1]))


def _table(tables: Mapping[str, Any], path: str, source: str) -> Mapping[str, Any]:
    node: Any = tables
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise _fail(source, path, "missing table", f"a [{path}] table")
        node = node[part]
    if not isinstance(node, Mapping):
        raise _fail(source, path, f"wrong type: got {_type_name(node)}", "a table")
    return node


def _keys(table: Mapping[str, Any], names: tuple[str, ...], path: str, source: str) -> None:
    for k in table:
        if k not in names:
            raise _fail(source, f"{path}.{k}", "unknown key", "one of: " + ", ".join(names))
    for k in names:
        if k not in table:
            raise _fail(source, f"{path}.{k}", "missing key", "a value")


def setup_from_tables(tables: Mapping[str, Any], source: str = "") -> Rpr3Setup:
    """Build the setup from the parsed tables of a 3-RPR configuration file.

    Parameters
    ----------
    tables : mapping
        ``tomllib`` output of ``configs/3rpr.toml`` (floats as float or
        ``Decimal``): ``[robot]`` (kind, tau_max), ``[robot.geometry]``
        intervals and ``[robot.nominal]`` values for every XI_NAMES key,
        ``[robot.dynamics]`` for every DYN_NAMES key, ``[encoder]``
        counts_per_m and reading, ``[sampling]`` period, ``[log]`` (optional)
        and ``[simulator]`` (optional).
    source : str
        File label for the messages.

    Raises
    ------
    ConfigError
        A missing or malformed key, naming it.
    """
    robot = _table(tables, "robot", source)
    kind = robot.get("kind")
    if kind != RPR3_KIND:
        raise _fail(source, "robot.kind", f"got {kind!r}", f'"{RPR3_KIND}"')
    geo = _table(tables, "robot.geometry", source)
    nom = _table(tables, "robot.nominal", source)
    dyn = _table(tables, "robot.dynamics", source)
    _keys(geo, XI_NAMES, "robot.geometry", source)
    _keys(nom, XI_NAMES, "robot.nominal", source)
    _keys(dyn, DYN_NAMES, "robot.dynamics", source)
    box = np.empty((len(XI_NAMES), 2))
    for i, k in enumerate(XI_NAMES):
        v = geo[k]
        if not isinstance(v, list) or len(v) != 2:
            raise _fail(source, f"robot.geometry.{k}", f"got {v!r}", "an interval [lo, hi]")
        box[i] = (_num(source, f"robot.geometry.{k}[0]", v[0]), _num(source, f"robot.geometry.{k}[1]", v[1]))
        if box[i, 0] > box[i, 1]:
            raise _fail(source, f"robot.geometry.{k}", "lower bound above upper bound", "[lo, hi] with lo <= hi")
    nominal = np.array([_num(source, f"robot.nominal.{k}", nom[k]) for k in XI_NAMES])
    dynamics = np.array([_num(source, f"robot.dynamics.{k}", dyn[k]) for k in DYN_NAMES])
    if "tau_max" not in robot:
        raise _fail(source, "robot.tau_max", "missing key", "the actuator force limit (N)")
    f_max = _num(source, "robot.tau_max", robot["tau_max"])
    enc = _table(tables, "encoder", source)
    if "counts_per_m" not in enc or isinstance(enc["counts_per_m"], bool) or not isinstance(enc["counts_per_m"], int):
        raise _fail(source, "encoder.counts_per_m", f"got {enc.get('counts_per_m')!r}", "an integer (counts per metre)")
    period = _num(source, "sampling.period", _table(tables, "sampling", source).get("period"))
    log = tables.get("log", {})
    if not isinstance(log, Mapping):
        raise _fail(source, "log", f"wrong type: got {_type_name(log)}", "a table")
    return _checked(Rpr3Setup(
        source=source, geometry=box, nominal=nominal, dynamics=dynamics, f_max=f_max,
        counts_per_m=int(enc["counts_per_m"]), reading=str(enc.get("reading", "pm1")), period=period,
        log_time=str(log.get("time", "time")), log_joints=tuple(log.get("joints", ("rho1", "rho2", "rho3"))),
        log_forces=tuple(log.get("torques", ("f1", "f2", "f3"))), length_unit=str(log.get("length_unit", "m")),
        settings=rpr3_settings(tables.get("simulator"), source),
    ))


def setup_from_config(config) -> Rpr3Setup:
    """Build the setup from a loaded :class:`~ampt_cli.config.schema.Config` of kind ``"3rpr"``.

    Uses ``robot.geometry`` / ``robot.nominal`` / ``robot.dynamics`` (dicts of
    enclosures keyed by XI_NAMES / DYN_NAMES), ``robot.tau_max``,
    ``encoder.counts_per_m`` and ``reading``, ``sampling.period``, the
    ``[log]`` columns and ``length_unit``, and the raw ``simulator`` table.
    Point values are the midpoints of their enclosures.
    """
    r = config.robot
    if r.kind != RPR3_KIND:
        raise _fail(config.source, "robot.kind", f"got {r.kind!r}", f'"{RPR3_KIND}"')
    box = np.array([[float(r.geometry[k][0]), float(r.geometry[k][1])] for k in XI_NAMES])
    return _checked(Rpr3Setup(
        source=config.source, geometry=box, nominal=np.array([_mid(r.nominal[k]) for k in XI_NAMES]),
        dynamics=np.array([_mid(r.dynamics[k]) for k in DYN_NAMES]), f_max=_mid(r.tau_max),
        counts_per_m=int(config.encoder.counts_per_m), reading=config.encoder.reading,
        period=_mid(config.sampling.period), log_time=config.log.time, log_joints=tuple(config.log.joints),
        log_forces=tuple(config.log.torques), length_unit=getattr(config.log, "length_unit", "m"),
        settings=rpr3_settings(config.simulator, config.source),
    ))


def _checked(s: Rpr3Setup) -> Rpr3Setup:
    src = s.source
    for name, cols in (("log.joints", s.log_joints), ("log.torques", s.log_forces)):
        if len(cols) != 3:
            raise _fail(src, name, f"{len(cols)} columns", "3 columns, one per leg")
    if s.counts_per_m <= 0:
        raise _fail(src, "encoder.counts_per_m", f"{s.counts_per_m}", "a positive integer")
    if not s.period > 0.0:
        raise _fail(src, "sampling.period", f"{s.period:g}", "a positive period (s)")
    if not s.f_max > 0.0:
        raise _fail(src, "robot.tau_max", f"{s.f_max:g}", "a positive force limit (N)")
    d = s.dynamics
    if d[0] <= 0.0 or d[1] <= 0.0 or np.any(d[2:5] < 0.0) or np.any(d[5:8] < 0.0):
        raise _fail(src, "robot.dynamics", "non-positive m or izz, or a negative ma or fs",
                    "m, izz > 0 and ma, fs >= 0")
    return s
