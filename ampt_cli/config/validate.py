"""Validation of merged raw TOML tables into the objects of ``schema.py``.

Every check raises :class:`ampt_cli.errors.ConfigError` with one line::

    <file>: <key.path>: <what is wrong> (expected <what>)

where ``<file>`` is the file the offending value came from (main file,
overlay, or ``command line``).  Unknown keys are reported before anything
else, because a misspelt key would otherwise surface as a confusing
"missing key".  ``[meta]`` and ``[simulator]`` are kept as raw tables and
their keys are not checked here.
"""

from __future__ import annotations

from decimal import Decimal

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ampt_cli.config._reader import MISSING, Origins, Reader, enclose_interval, type_name
from ampt_cli.config.plausible import implausible_values
from ampt_cli.config.schema import (
    BaselineSettings,
    StreamSettings,
    Config,
    EncoderSettings,
    InitialSettings,
    LogSettings,
    RobotSettings,
    SamplingSettings,
    TrackerSettings,
    UncertaintySettings,
)
from ampt_cli.interval.constants import enclose_decimal
from ampt_cli.errors import ConfigError

__all__ = [
    "Origins",
    "RobotLayout",
    "ENCODER_READINGS",
    "ANGLE_UNITS",
    "TORQUE_UNITS",
    "build_config",
    "type_name",
]

ENCODER_READINGS = ("pm1", "floor", "round")
ANGLE_UNITS = ("rad", "deg", "counts")
TORQUE_UNITS = ("N*m", "N.m", "Nm")  # all mean newton-metre; stored as "N*m"
LENGTH_UNITS = ("m", "mm", "counts")  # prismatic joints
FORCE_UNITS = ("N",)  # prismatic actuators
JOINT_KINDS = ("revolute", "prismatic")
MAX_LINEAR_SPEED = 5.0
"""m/s, default ``log.max_joint_speed`` of prismatic joints: a lab linear axis of 0.2 kg moving mass at
50 N accelerates at most at 250 m/s²; over a stroke of ~0.2 m it reaches about √(250 · 0.1) = 5 m/s
(accelerate over half, brake over the other half).  A wrapped 16-bit counter of 1 µm counts jumps by
65.5 mm (16 m/s at 4 ms); a re-homing by tens of mm."""

_SECTIONS = ("robot", "encoder", "sampling", "uncertainty", "initial", "tracker", "log", "baselines", "stream")
_RAW_TABLES = ("meta", "simulator")  # free content, validated elsewhere


@dataclass(frozen=True)
class RobotLayout:
    """What validation needs to know about a robot kind.

    ``geometry`` and ``dynamics`` are the exact key sets of
    ``[robot.geometry]`` / ``[robot.nominal]`` and ``[robot.dynamics]``;
    ``legs`` is the number of actuated joints (working modes, log columns),
    ``pose_dim`` the dimension of the pose (initial boxes, pose split).
    ``positive_geometry`` are lengths (m), ``offset_geometry`` encoder
    offsets (rad, or m for prismatic joints); both feed the plausibility
    warnings.  ``joint`` says which encoder resolution and log units apply,
    ``working_modes`` whether ``[robot] working_modes`` exists, ``rotates``
    whether ``[uncertainty] platform_moment`` does.
    """

    geometry: tuple[str, ...]
    dynamics: tuple[str, ...]
    legs: int
    pose_dim: int
    positive_geometry: tuple[str, ...] = ()
    positive_dynamics: tuple[str, ...] = ()
    nonnegative_dynamics: tuple[str, ...] = ()
    offset_geometry: tuple[str, ...] = ()
    joint: str = "revolute"  # actuated joints: "revolute" (rad, N·m) or "prismatic" (m, N)
    working_modes: bool = True  # legs with several inverse-kinematics solutions ([robot] working_modes)
    rotates: bool = False  # the pose has an orientation ([uncertainty] platform_moment applies)
    joint_inertias: tuple[str, ...] = ()  # dynamics on the joint side (ZZ q̈ of eq. 38): εq̈'s share of the bound


def _fields(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls))


def _default(cls: type, name: str) -> Any:
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    if isinstance(f.default, float):  # read as the TOML reader reads a decimal text
        return Decimal(repr(f.default))
    return f.default


def _sweep_unknown(r: Reader, tables: Mapping, layout: RobotLayout) -> None:
    """Report unknown keys everywhere except [meta] and [simulator]."""
    sections = {
        "robot": _fields(RobotSettings),
        "encoder": _fields(EncoderSettings),
        "sampling": _fields(SamplingSettings),
        "uncertainty": _fields(UncertaintySettings),
        "initial": _fields(InitialSettings),
        "tracker": _fields(TrackerSettings),
        "log": tuple(f for f in _fields(LogSettings) if f != "joint_kind"),  # joint_kind comes from the robot
        "baselines": _fields(BaselineSettings),
        "stream": _fields(StreamSettings),
    }
    nested = {
        ("robot", "geometry"): layout.geometry,
        ("robot", "nominal"): layout.geometry,
        ("robot", "dynamics"): layout.dynamics,
        ("tracker", "param_split"): layout.geometry,
        ("tracker", "union_param_split"): layout.geometry,
        ("tracker", "geometry_branches"): layout.geometry,
    }
    for name, known in sections.items():
        table = tables.get(name)
        if isinstance(table, Mapping):
            r.unknown_keys(table, (name,), known)
    for (outer, inner), known in nested.items():
        table = tables.get(outer, {}).get(inner) if isinstance(tables.get(outer), Mapping) else None
        if isinstance(table, Mapping):
            r.unknown_keys(table, (outer, inner), known)


def _robot(r: Reader, t: Mapping, kind: str, layout: RobotLayout) -> RobotSettings:
    p = ("robot",)
    geo_t = r.table(t, (*p, "geometry"))
    geometry = {}
    for name in layout.geometry:
        path = (*p, "geometry", name)
        lo, hi = r.interval(r.get(geo_t, path), path)
        if name in layout.positive_geometry and lo <= 0:
            r.fail(path, f"lower bound {lo} is not positive", "a length > 0 m")
        geometry[name] = enclose_interval(lo, hi)
    nom_t = r.table(t, (*p, "nominal"))
    nominal = {}
    for name in layout.geometry:
        path = (*p, "nominal", name)
        # no containment check: Table I's own l12 nominal (0.090) lies below
        # its interval [0.090019, 0.090201]
        nominal[name] = enclose_decimal(r.number(r.get(nom_t, path), path))
    dyn_t = r.table(t, (*p, "dynamics"))
    dynamics = {}
    for name in layout.dynamics:
        path = (*p, "dynamics", name)
        if name in layout.positive_dynamics:
            dynamics[name] = r.point(r.get(dyn_t, path), path, 0, strict=True)
        elif name in layout.nonnegative_dynamics:
            dynamics[name] = r.point(r.get(dyn_t, path), path, 0)
        else:
            dynamics[name] = r.point(r.get(dyn_t, path), path)
    tau_path = (*p, "tau_max")
    tau_max = r.point(r.get(t, tau_path), tau_path, 0, strict=True)
    wm_path = (*p, "working_modes")
    if not layout.working_modes:
        if "working_modes" in t:
            r.fail(wm_path, f"the {kind}'s legs have one inverse kinematics each", "no working_modes key")
        return RobotSettings(kind, geometry, nominal, dynamics, tau_max, ())
    modes = r.array(r.get(t, wm_path), wm_path, layout.legs, "signs (+1 or -1)")
    for i, m in enumerate(modes):
        if isinstance(m, bool) or not isinstance(m, int) or m not in (-1, 1):
            r.fail((*p, f"working_modes[{i}]"), f"got {m!r}", "+1 or -1")
    return RobotSettings(kind, geometry, nominal, dynamics, tau_max, tuple(modes))


def _encoder(r: Reader, tables: Mapping, kind: str, layout: RobotLayout) -> EncoderSettings:
    t = r.table(tables, ("encoder",))
    key, other = ("counts_per_m", "counts_per_rev") if layout.joint == "prismatic" else ("counts_per_rev", "counts_per_m")
    if other in t:
        r.fail(("encoder", other), f"the {kind}'s actuated joints are {layout.joint}",
               f"encoder.{key} ({'counts per metre' if key == 'counts_per_m' else 'counts per revolution'})")
    counts = r.integer(r.get(t, ("encoder", key)), ("encoder", key), minimum=1)
    path = ("encoder", "reading")
    reading = r.choice(r.get(t, path, _default(EncoderSettings, "reading")), path, ENCODER_READINGS, "encoder reading")
    if key == "counts_per_m":
        return EncoderSettings(0, reading, counts)
    return EncoderSettings(counts, reading)


def _sampling(r: Reader, tables: Mapping) -> SamplingSettings:
    t = r.table(tables, ("sampling",))
    path = ("sampling", "period")
    v = r.number(r.get(t, path), path)
    if v <= 0:
        r.fail(path, f"sample time {v} s is not positive", "a period > 0 s")
    jpath = ("sampling", "jitter_tolerance")
    jitter = r.bounded(r.get(t, jpath, _default(SamplingSettings, "jitter_tolerance")), jpath, 0)
    if jitter >= 1:
        r.fail(jpath, f"{jitter} is too large", "a fraction of the period, 0 <= jitter_tolerance < 1")
    gpath = ("sampling", "max_gap")
    max_gap = r.integer(r.get(t, gpath, _default(SamplingSettings, "max_gap")), gpath, minimum=1)
    return SamplingSettings(enclose_decimal(v), float(jitter), max_gap)


def _uncertainty(r: Reader, tables: Mapping, kind: str, layout: RobotLayout) -> UncertaintySettings:
    p = ("uncertainty",)
    t = r.table(tables, p)
    pct = r.bounded(r.get(t, (*p, "torque_percent")), (*p, "torque_percent"), 0)
    force_path = (*p, "platform_force")
    raw_force = t.get("platform_force", MISSING)
    force = _default(UncertaintySettings, "platform_force") if raw_force is MISSING else r.point(raw_force, force_path, 0)
    wpath = (*p, "torque_window")
    window = r.integer(r.get(t, wpath, _default(UncertaintySettings, "torque_window")), wpath, minimum=0)
    mpath = (*p, "platform_moment")
    raw_moment = t.get("platform_moment", MISSING)
    if raw_moment is MISSING:
        moment = _default(UncertaintySettings, "platform_moment")
    elif not layout.rotates:
        r.fail(mpath, f"the {kind}'s pose has no orientation", "no platform_moment key (platform_force bounds its forces)")
    else:
        moment = r.point(raw_moment, mpath, 0)
    return UncertaintySettings(float(pct), force, window, moment)


def _wrong_box_size(r: Reader, path: tuple[str, ...], kind: str, got: int) -> None:
    """A start box of the wrong size from an option, or from an overlay made for the other robot: their own
    line (config/poses.py); otherwise the generic array message follows."""
    from ampt_cli.config.poses import POSE_NAMES, ROBOT_CONFIGS, ROBOT_NAMES, pairs_message, robot_fitting

    where = r.label(path)
    if where.startswith("--"):  # --x0, --v0: the options' own message
        raise ConfigError(pairs_message(where, kind, got))
    names = POSE_NAMES[kind]
    other = robot_fitting(got, kind)
    key = ".".join(path)
    if other is not None and where not in (r.main_label, "command line"):  # an overlay made for another robot
        raise ConfigError(
            f"{where}: {key}: {got} intervals, the pose of the {ROBOT_NAMES[other]} ({', '.join(POSE_NAMES[other])}), "
            f"but the configuration {r.main_label} is a {ROBOT_NAMES[kind]} ({', '.join(names)}): the log's start box "
            f"fits another robot (expected --config {ROBOT_CONFIGS[other]} for a {ROBOT_NAMES[other]} log)")


def _initial(r: Reader, tables: Mapping, layout: RobotLayout, kind: str | None = None) -> InitialSettings:
    t = r.table(tables, ("initial",))
    boxes = {}
    for name, unit in (("pose", "m"), ("velocity", "m/s")):
        path = ("initial", name)
        what = f"[lo, hi] intervals ({unit}), one per pose coordinate"
        value = r.get(t, path)
        if isinstance(value, list) and len(value) != layout.pose_dim and kind is not None:
            _wrong_box_size(r, path, kind, len(value))
        rows = r.array(value, path, layout.pose_dim, what)
        for i, row in enumerate(rows):
            # a bare number would be a point box: [0.08, 0.10] is one interval
            # written for the whole pose, not x = 0.08 and y = 0.10
            if not isinstance(row, list):
                r.fail((*path[:-1], f"{name}[{i}]"), f"got a {type_name(row)}, not an interval",
                       f"an array of {layout.pose_dim} {what}, e.g. {name} = [[0.08, 0.10], [0.06, 0.08]]")
        boxes[name] = tuple(enclose_interval(*r.interval(row, (*path[:-1], f"{name}[{i}]"))) for i, row in enumerate(rows))
    return InitialSettings(boxes["pose"], boxes["velocity"])


def _tracker(r: Reader, tables: Mapping, layout: RobotLayout) -> TrackerSettings:
    p = ("tracker",)
    t = r.table(tables, p, required=False)

    def opt(name: str) -> tuple[Any, tuple[str, ...]]:
        return r.get(t, (*p, name), _default(TrackerSettings, name)), (*p, name)

    kmax = r.integer(*opt("kmax"), minimum=1)
    delta = r.bounded(*opt("delta"), 1)
    epsilon = r.bounded(*opt("epsilon"), 0)
    success = r.bounded(*opt("success_width"), 0, strict=True)
    dv, dpath = opt("diverged_width")
    diverged = r.bounded(dv, dpath, 0, strict=True)
    if diverged <= success:
        r.fail(dpath, f"{diverged} is not above tracker.success_width {success}", "diverged_width > success_width")
    dec_value, dec_path = opt("decimation")
    decimation = r.integer(dec_value, dec_path, minimum=1)
    if decimation != 1:  # refused here so that `config check` refuses what `track` would
        r.fail(dec_path, f"{decimation} is not supported",
               "1: tracking every n-th sample breaks the well-sampled hypothesis of eqs. 34-35")
    newton = r.integer(*opt("newton_iterations"), minimum=0)
    sv, spath = opt("pose_split")
    if isinstance(sv, tuple):
        sv = list(sv)
    split = r.array(sv, spath, layout.pose_dim, "integers >= 1")
    pose_split = tuple(r.integer(n, (*p, f"pose_split[{i}]"), minimum=1) for i, n in enumerate(split))
    ppath = (*p, "param_split")
    pt = r.table(t, ppath, required=False) if "param_split" in t else _default(TrackerSettings, "param_split")
    param_split = {k: r.integer(v, (*ppath, k), minimum=1) for k, v in pt.items()}
    upath = (*p, "union_param_split")
    ut = r.table(t, upath, required=False) if "union_param_split" in t else {}
    union_param_split = {k: r.integer(v, (*upath, k), minimum=1) for k, v in ut.items()}
    gpath = (*p, "geometry_branches")
    gt = r.table(t, gpath, required=False) if "geometry_branches" in t else {}
    geometry_branches = {k: r.integer(v, (*gpath, k), minimum=1) for k, v in gt.items()}
    max_boxes = r.integer(*opt("max_boxes"), minimum=1)
    split_width = r.bounded(*opt("split_width"), 0, strict=True)
    split_horizon = r.bounded(*opt("split_horizon"), 0)
    split_passes = r.integer(*opt("split_passes"), minimum=0)
    retry_depth = r.integer(*opt("retry_depth"), minimum=0)
    absorb = r.bounded(*opt("absorb"), 0)
    refine_passes = r.integer(*opt("refine_passes"), minimum=0)
    return TrackerSettings(
        refine_passes=refine_passes,
        union_param_split=union_param_split,
        geometry_branches=geometry_branches,
        absorb=float(absorb),
        max_boxes=max_boxes,
        split_width=float(split_width),
        split_horizon=float(split_horizon),
        split_passes=split_passes,
        retry_depth=retry_depth,
        kmax=kmax,
        delta=float(delta),
        epsilon=float(epsilon),
        success_width=float(success),
        diverged_width=float(diverged),
        decimation=decimation,
        pose_split=pose_split,
        param_split=param_split,
        newton_iterations=newton,
    )


def _log(r: Reader, tables: Mapping, layout: RobotLayout) -> LogSettings:
    p = ("log",)
    t = r.table(tables, p, required=False)

    def opt(name: str) -> tuple[Any, tuple[str, ...]]:
        value = r.get(t, (*p, name), _default(LogSettings, name))
        return (list(value) if isinstance(value, tuple) else value), (*p, name)

    time = r.string(*opt("time"))
    columns = {}
    for name in ("joints", "torques"):
        value, path = opt(name)
        names = r.array(value, path, layout.legs, "column names, one per joint")
        columns[name] = tuple(r.string(c, (*p, f"{name}[{i}]")) for i, c in enumerate(names))
    prismatic = layout.joint == "prismatic"
    wrong = "angle_unit" if prismatic else "length_unit"
    if wrong in t:
        r.fail((*p, wrong), f"the robot's actuated joints are {layout.joint}",
               "log.length_unit (m, mm or counts)" if prismatic else "log.angle_unit (rad, deg or counts)")
    if prismatic:
        angle_unit = _default(LogSettings, "angle_unit")
        length_unit = r.choice(*opt("length_unit"), LENGTH_UNITS, "length unit")
        value, path = r.get(t, (*p, "torque_unit"), "N"), (*p, "torque_unit")
        effort = r.choice(value, path, FORCE_UNITS, "force unit (prismatic actuators)")
    else:
        angle_unit = r.choice(*opt("angle_unit"), ANGLE_UNITS, "angle unit")
        r.choice(*opt("torque_unit"), TORQUE_UNITS, "torque unit")
        length_unit, effort = _default(LogSettings, "length_unit"), "N*m"
    counter_bits = r.integer(*opt("counter_bits"), minimum=0, maximum=64)
    min_samples = r.integer(*opt("min_samples"), minimum=3)  # central differences need 3
    header = r.boolean(*opt("header"))
    mat_var = None if t.get("mat_var") is None else r.string(*opt("mat_var"))
    yout = None
    if t.get("yout_columns") is not None:
        value, path = opt("yout_columns")
        if not isinstance(value, list) or not value:
            r.wrong_type(path, value, "an array of column names, one per column of yout")
        yout = tuple(r.string(c, (*p, f"yout_columns[{i}]")) for i, c in enumerate(value))
        if len(set(yout)) != len(yout):
            dup = next(c for c in yout if yout.count(c) > 1)
            r.fail(path, f"{dup!r} appears twice", "one distinct name per column of yout")
    spath = (*p, "max_joint_speed")
    speed_default = _default(LogSettings, "max_joint_speed") if not prismatic else Decimal(repr(MAX_LINEAR_SPEED))
    speed = r.bounded(r.get(t, spath, speed_default), spath, 0, strict=True)
    return LogSettings(time, columns["joints"], columns["torques"], angle_unit, effort, counter_bits, min_samples,
                       header, mat_var, yout, float(speed), length_unit, layout.joint)


def _stream(r: Reader, tables: Mapping) -> StreamSettings:
    """``[stream]`` (optional): the UDP sample layout and the idle timeout of ``ampt stream``."""
    p = ("stream",)
    t = r.table(tables, p, required=False)
    fields = r.get(t, (*p, "fields"), [])
    if not isinstance(fields, list) or not all(isinstance(f, str) and f for f in fields):
        r.fail((*p, "fields"), f"{fields!r} is not a list of column names", 'names of [log] columns, e.g. ["time", "q1"]')
    if len(set(fields)) != len(fields):
        r.fail((*p, "fields"), "a name appears twice", "each [log] column once")
    vtype = r.choice(r.get(t, (*p, "value_type"), "float64"), (*p, "value_type"), ("float64", "float32"), "a value type")
    order = r.choice(r.get(t, (*p, "byte_order"), "little"), (*p, "byte_order"), ("little", "big"), "a byte order")
    idle = r.bounded(r.get(t, (*p, "idle"), _default(StreamSettings, "idle")), (*p, "idle"), 0, strict=True)
    return StreamSettings(tuple(fields), vtype, order, float(idle))


def _baselines(r: Reader, tables: Mapping) -> BaselineSettings:
    """``[baselines]`` (optional): vmax (m/s) and amax (m/s²), each > 0."""
    p = ("baselines",)
    t = r.table(tables, p, required=False)
    out = {}
    for name, what in (("vmax", "a speed > 0 m/s"), ("amax", "an acceleration > 0 m/s^2")):
        path = (*p, name)
        raw = t.get(name, MISSING)
        if raw is MISSING:
            out[name] = _default(BaselineSettings, name)
            continue
        v = r.number(raw, path)
        if v <= 0:
            r.fail(path, f"{v} is not positive", what)
        out[name] = enclose_decimal(v)
    return BaselineSettings(**out)


def build_config(
    tables: Mapping[str, Any],
    *,
    origins: Origins,
    main_label: str,
    layouts: Mapping[str, RobotLayout],
    source: str,
    raw_hash: str,
) -> Config:
    """Validate merged raw tables into a :class:`Config`.

    Parameters
    ----------
    tables : mapping
        Merged tables as read by tomllib (floats as ``Decimal``).
    origins : dict
        Key path -> file label, for the messages.
    main_label : str
        File named when a path has no recorded origin (missing keys).
    layouts : mapping
        Known robot kinds -> their :class:`RobotLayout`.
    source, raw_hash : str
        Copied into the result.

    Raises
    ------
    ConfigError
        The first problem found, as one line.
    """
    r = Reader(origins, main_label)
    r.unknown_keys(tables, (), _SECTIONS + _RAW_TABLES)
    robot_t = r.table(tables, ("robot",))
    kind = r.string(r.get(robot_t, ("robot", "kind")), ("robot", "kind"))
    if kind not in layouts:
        r.fail(("robot", "kind"), f"unknown robot kind {kind!r}", "one of: " + ", ".join(layouts))
    layout = layouts[kind]
    _sweep_unknown(r, tables, layout)
    raw = {name: dict(r.table(tables, (name,), required=False)) for name in _RAW_TABLES}
    robot = _robot(r, robot_t, kind, layout)
    return Config(
        source=source,
        robot=robot,
        encoder=_encoder(r, tables, kind, layout),
        sampling=_sampling(r, tables),
        uncertainty=_uncertainty(r, tables, kind, layout),
        initial=_initial(r, tables, layout, kind),
        tracker=_tracker(r, tables, layout),
        log=_log(r, tables, layout),
        baselines=_baselines(r, tables),
        stream=_stream(r, tables),
        meta=raw["meta"],
        simulator=raw["simulator"],
        raw_hash=raw_hash,
        warnings=tuple(implausible_values(r, robot_t, robot, layout)),
        origins=dict(origins),
    )
