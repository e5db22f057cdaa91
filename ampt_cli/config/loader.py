"""Reading configuration files: TOML, log overlays, command-line overrides.

A configuration is the main file (``configs/dextar.toml``), deep-merged with
the overlay of a log (``run7.toml`` beside ``run7.csv``) and then with
command-line overrides; later wins, tables are merged key by key, arrays and
scalars are replaced whole.  The merged tables are validated as a whole
(:mod:`ampt_cli.config.validate`) and every error names the file the
offending value came from.

Floats are read with ``parse_float=decimal.Decimal`` so the decimal text of
the file survives until it is enclosed (``enclose_decimal``); the nearest
double of ``0.118`` is never taken for ``0.118``.
"""

from __future__ import annotations

import copy
import datetime as _dt
import hashlib
import json
import re
import tomllib
import warnings
from collections.abc import Mapping
from decimal import Decimal
from pathlib import Path
from typing import Any

from ampt_cli.config.schema import Config
from ampt_cli.config.validate import Origins, RobotLayout, build_config
from ampt_cli.errors import AmptWarning, ConfigError, InputError

__all__ = [
    "KNOWN_ROBOT_KINDS",
    "ROBOT_LAYOUTS",
    "robot_layout",
    "OVERRIDES_LABEL",
    "LABELS_KEY",
    "dotted_to_nested",
    "load_config",
    "config_for_log",
    "overlay_path_for",
    "read_toml",
    "merge_tables",
    "parse_overrides",
    "raw_hash",
    "jsonable",
]


def robot_layout(kind: str) -> RobotLayout:
    """What validation needs to know about robot ``kind``, from its spec (``robots/<name>/spec.py``).

    ``KeyError`` for a kind no robot registers; a registered robot whose spec
    does not load raises its :class:`~ampt_cli.errors.RobotPluginError`.
    """
    from ampt_cli.robots.registry import spec

    s = spec(kind)
    return RobotLayout(
        geometry=s.geometry, dynamics=s.dynamics, legs=s.n_joint, pose_dim=s.n_pose,
        positive_geometry=s.positive_geometry, positive_dynamics=s.positive_dynamics,
        nonnegative_dynamics=s.nonnegative_dynamics, offset_geometry=s.offset_geometry, joint=s.joint,
        working_modes=s.working_modes, rotates=s.rotates, joint_inertias=s.joint_inertias,
    )


class _Layouts(Mapping):
    """Robot kind -> :class:`RobotLayout`; iterating reads the registered kinds only, a lookup loads one spec."""

    def __getitem__(self, kind: str) -> RobotLayout:
        from ampt_cli.robots.registry import kinds

        if kind not in kinds():
            raise KeyError(kind)
        return robot_layout(kind)

    def __iter__(self):
        from ampt_cli.robots.registry import kinds

        return iter(kinds())

    def __len__(self) -> int:
        from ampt_cli.robots.registry import kinds

        return len(kinds())


ROBOT_LAYOUTS: Mapping[str, RobotLayout] = _Layouts()
"""Every registered robot's layout (``robots/registry.py``), loaded when looked up."""


def __getattr__(name: str):
    if name == "KNOWN_ROBOT_KINDS":  # the registered robots' config keys (not read at import: start-up time)
        from ampt_cli.robots.registry import kinds

        return kinds()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


OVERRIDES_LABEL = "command line"
"""Name used in error messages for values given as command-line overrides."""

LABELS_KEY = "__labels__"
"""A key of ``overrides``: ``{"initial.pose": "--x0"}`` names the option a value came from, for the messages."""

_TOML_POS = re.compile(r"^(?P<what>.*?)\s*\((?:at line (?P<line>\d+), column (?P<col>\d+)|at end of document)\)$")


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse one TOML file, floats kept as :class:`decimal.Decimal`.

    Parameters
    ----------
    path : str or Path
        The file; its text form is used in error messages.

    Returns
    -------
    dict
        The tables as ``tomllib`` gives them (floats are ``Decimal``).

    Raises
    ------
    ConfigError
        The file cannot be read, is not UTF-8, or is not valid TOML (the
        message gives tomllib's line and column).
    """
    label = str(path)
    try:
        with open(path, "rb") as f:
            return tomllib.load(f, parse_float=Decimal)
    except FileNotFoundError:
        raise ConfigError(f"{label}: file not found (expected an existing TOML file)") from None
    except IsADirectoryError:
        raise ConfigError(f"{label}: is a directory (expected a TOML file)") from None
    except OSError as exc:
        raise ConfigError(f"{label}: cannot read: {exc.strerror} (expected a readable TOML file)") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{label}: not UTF-8 text (expected a UTF-8 TOML file)") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: {_syntax_where(str(exc))} (expected valid TOML)") from None


def _syntax_where(message: str) -> str:
    """``'Invalid value (at line 3, column 7)'`` -> ``'line 3, column 7: invalid value'``."""
    m = _TOML_POS.match(message.strip())
    if not m:
        return f"TOML syntax error: {message}"
    what = m["what"][:1].lower() + m["what"][1:]
    where = f"line {m['line']}, column {m['col']}" if m["line"] else "end of document"
    return f"{where}: TOML syntax error: {what}"


def merge_tables(
    base: Mapping[str, Any],
    over: Mapping[str, Any],
    origins: Origins | None = None,
    label: str = "",
    _prefix: tuple[str, ...] = (),
) -> dict[str, Any]:
    """Deep-merge ``over`` into a copy of ``base`` (later wins).

    Tables present in both are merged key by key; any other value of
    ``over`` (scalar, array, or a table replacing a non-table) replaces the
    one in ``base``.  When ``origins`` is given, it records ``label`` for the
    key path of every value taken from ``over``.
    """
    out = {k: copy.deepcopy(v) for k, v in base.items()}
    for key, value in over.items():
        path = (*_prefix, key)
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge_tables(out[key], value, origins, label, path)
        else:
            out[key] = copy.deepcopy(dict(value) if isinstance(value, Mapping) else value)
            if origins is not None:
                _mark(origins, path, value, label)
        if origins is not None and isinstance(value, Mapping):
            origins.setdefault(path, label)
    return out


def _mark(origins: Origins, path: tuple[str, ...], value: Any, label: str) -> None:
    # A replaced value owns its whole subtree (drop stale entries below it).
    for p in [p for p in origins if p[: len(path)] == path]:
        del origins[p]
    origins[path] = label
    if isinstance(value, Mapping):
        for k, v in value.items():
            _mark(origins, (*path, k), v, label)


def _normalize_override(value: Any) -> Any:
    """Python values given as overrides, in the form tomllib would give."""
    if isinstance(value, float):
        # repr is the shortest text that reads back to the same double: what
        # the user typed, in practice.
        return Decimal(repr(value))
    if isinstance(value, Mapping):
        return {str(k): _normalize_override(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_normalize_override(v) for v in value]
    return value


def dotted_to_nested(overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``{"initial.pose": v, "tracker": {"kmax": 20}}`` -> nested tables (the dotted keys of ``--set``).

    A dotted key and a nested table may both be given; they are merged, and a
    key given twice is an error.
    """
    out: dict[str, Any] = {}
    for key, value in overrides.items():
        if key == LABELS_KEY:
            continue
        parts = [p.strip() for p in str(key).split(".")]
        if not all(parts):
            raise InputError(f"overrides: {key!r}: an empty part in a dotted key (expected e.g. tracker.kmax)")
        value = dotted_to_nested(value) if isinstance(value, Mapping) else value
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise InputError(f"overrides: {key!r} conflicts with another value of {p!r} (expected one value per key)")
        last = parts[-1]
        if isinstance(value, dict) and isinstance(node.get(last), dict):
            node[last] = merge_tables(node[last], value)
        elif last in node:
            raise InputError(f"overrides: {key!r} is given twice (expected one value per key)")
        else:
            node[last] = value
    return out


def parse_overrides(items: list[str] | tuple[str, ...] | None, option: str = "--set") -> dict[str, Any]:
    """Turn ``["tracker.kmax=20", "log.angle_unit=deg"]`` into a nested dict.

    The value is read as a TOML value (``20``, ``1.5``, ``[0.08, 0.1]``,
    ``"deg"``); a value that is not valid TOML is taken as a bare string.

    Raises
    ------
    InputError
        An item has no ``=`` or an empty key.
    """
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        parts = [p.strip() for p in key.split(".")]
        if not sep or not all(parts):
            raise InputError(f"{option} {item!r}: not KEY=VALUE (expected e.g. tracker.kmax=20)")
        try:
            value = tomllib.loads(f"v = {text}", parse_float=Decimal)["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        node = out
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise InputError(f"{option} {item!r}: {'.'.join(parts)} conflicts with an earlier value (expected one value per key)")
            node = nxt
        node[parts[-1]] = value
    return out


def jsonable(value: Any) -> Any:
    """Raw TOML values as plain JSON data (``Decimal`` -> its text, dates -> ISO 8601)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, Decimal):
        return str(value)
    if isinstance(value, (_dt.date, _dt.time)):  # datetime is a date
        return value.isoformat()
    return value


def raw_hash(tables: Mapping[str, Any]) -> str:
    """sha256 (hex) of a canonical JSON of the merged raw tables."""
    text = json.dumps(jsonable(tables), sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def overlay_path_for(log_path: str | Path) -> Path | None:
    """The overlay of a log: ``run7.csv`` (or ``run7.csv.gz``, ``run7.zip``) -> ``run7.toml`` beside it, if present.

    Returns ``None`` when there is no such file (or the log is itself a
    ``.toml`` file).
    """
    log_path = Path(log_path)
    if log_path.suffix.lower() == ".toml":
        return None
    name = log_path.name
    if name.lower().endswith((".gz", ".bz2", ".xz")):  # run7.csv.gz -> run7.toml, as for run7.csv
        name = name.rsplit(".", 1)[0]
    candidate = log_path.with_name(name).with_suffix(".toml")
    return candidate if candidate.is_file() else None


def load_config(
    path: str | Path,
    overlay: str | Path | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> Config:
    """Read, merge and validate a configuration.

    Parameters
    ----------
    path : str or Path
        Main TOML file (the robot set-up).
    overlay : str or Path, optional
        A second TOML file merged over the main one (any subset of the
        layout, plus ``[meta]``).
    overrides : mapping, optional
        Merged last (command line): nested dicts (``{"initial": {"pose": ...}}``)
        or the dotted keys ``--set`` takes (``{"initial.pose": [[0.0, 0.01], ...]}``),
        or both; Python floats are taken as the decimal text of their ``repr``.
        ``overrides[LABELS_KEY]`` (``{"initial.pose": "--x0"}``) names the
        command-line option of a value in the error messages.

    Returns
    -------
    Config
        ``source`` lists the files (``"configs/dextar.toml + run7.toml"``),
        ``raw_hash`` identifies the merged tables.

    Raises
    ------
    ConfigError
        One line: ``<file>: <key.path>: <what is wrong> (expected <what>)``.

    Warns
    -----
    AmptWarning
        One per implausible value (``Config.warnings``,
        :mod:`ampt_cli.config.plausible`).
    """
    main_label = str(path)
    origins: Origins = {}
    tables = merge_tables({}, read_toml(path), origins, main_label)
    sources = [main_label]
    if overlay is not None:
        tables = merge_tables(tables, read_toml(overlay), origins, str(overlay))
        sources.append(str(overlay))
    if overrides:
        labels = overrides.get(LABELS_KEY) or {}
        tables = merge_tables(tables, _normalize_override(dotted_to_nested(overrides)), origins, OVERRIDES_LABEL)
        sources.append(OVERRIDES_LABEL)
        for dotted, option in labels.items():
            origins[tuple(dotted.split("."))] = option
    cfg = build_config(
        tables,
        origins=origins,
        main_label=main_label,
        layouts=ROBOT_LAYOUTS,
        source=" + ".join(sources),
        raw_hash=raw_hash(tables),
    )
    for message in cfg.warnings:
        warnings.warn(message, AmptWarning, stacklevel=2)
    return cfg


def config_for_log(
    config_path: str | Path,
    log_path: str | Path,
    overrides: Mapping[str, Any] | None = None,
) -> Config:
    """The configuration a log is tracked with.

    The main file, merged with the log's overlay when one exists
    (:func:`overlay_path_for`), then with the command-line ``overrides``:
    the dotted keys ``--set`` accepts (``{"initial.pose": [[-0.01, 0.0],
    [0.1, 0.11]], "tracker.kmax": 20}``) or nested dicts
    (``{"initial": {"pose": ...}}``), as :func:`load_config` takes them.
    """
    return load_config(config_path, overlay=overlay_path_for(log_path), overrides=overrides)
