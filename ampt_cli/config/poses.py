"""The pose of each robot kind, by name: the one place that checks a start box's size.

``--x0`` / ``--v0`` (every verb that tracks), ``[initial] pose`` /
``velocity`` of a file or an overlay and the library's ``x0`` / ``v0``
arguments are all checked here, so that a box of the wrong size gets the
same one line wherever it came from: which option or file, how many LO,HI
pairs the robot needs and the names of its pose coordinates.  A box that
fits another robot says so, and names that robot's configuration (a 3-RPR
log tracked with the DexTAR configuration).  The names come from the
robots' specs (``robots/<name>/spec.py``, through ``robots/registry.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

from ampt_cli.errors import InputError

__all__ = ["POSE_NAMES", "ROBOT_NAMES", "ROBOT_CONFIGS", "LOG_COLUMNS", "robot_of_columns", "other_robot_hint", "pairs_message", "check_pairs", "robot_fitting"]

def _specs() -> dict:
    from ampt_cli.robots.registry import specs

    return specs()


def _spec(kind: str):
    """The spec of ``kind``, or None when no robot registers it (or it does not load)."""
    from ampt_cli.errors import RobotPluginError
    from ampt_cli.robots.registry import spec

    try:
        return spec(kind)
    except (KeyError, RobotPluginError):
        return None


def __getattr__(name: str) -> dict:
    """``POSE_NAMES``, ``ROBOT_NAMES``, ``ROBOT_CONFIGS``, ``LOG_COLUMNS``: by robot kind, from the specs
    (``robots/<name>/spec.py``), read when asked for (start-up time)."""
    field = {"POSE_NAMES": "pose_names", "ROBOT_NAMES": "label", "ROBOT_CONFIGS": "config",
             "LOG_COLUMNS": "log_columns"}.get(name)
    if field is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return {k: getattr(s, field) for k, s in _specs().items()}


def robot_of_columns(names, wanted=()) -> str | None:
    """The robot kind whose shipped ``[log]`` columns are all among ``names`` (and are not ``wanted``)."""
    have = {str(n).strip().casefold() for n in names}
    want = {str(n).strip().casefold() for n in wanted}
    for kind, s in _specs().items():
        cols = s.log_columns
        if cols and {c.casefold() for c in cols} <= have and not {c.casefold() for c in cols} <= want:
            return kind
    return None


def other_robot_hint(names, wanted=()) -> str:
    """``"; these are the columns of a 3-RPR log (expected --config configs/3rpr.toml)"``, or ``""``."""
    kind = robot_of_columns(names, wanted)
    if kind is None:
        return ""
    s = _spec(kind)
    return (f"; the log's columns ({', '.join(s.log_columns)}) fit another robot, the {s.label}: "
            f"track it with --config {s.config}")


def robot_fitting(n: int, kind: str) -> str | None:
    """The other robot kind whose pose has ``n`` coordinates (``None`` if none does)."""
    return next((k for k, s in _specs().items() if k != kind and s.n_pose == n), None)


def pairs_message(option: str, kind: str, got: int) -> str:
    """``--x0: expected 3 LO,HI pairs (x, y, phi) for the 3-RPR, got 2`` (and the robot it fits, if any)."""
    s = _spec(kind)
    if s is None:
        return f"{option}: {got} LO,HI pairs do not fit the robot {kind!r}"
    names, robot = s.pose_names, s.label
    return f"{option}: expected {len(names)} LO,HI pairs ({', '.join(names)}) for the {robot}, got {got}"


def check_pairs(pairs: Sequence | None, option: str, kind: str) -> None:
    """Raise :class:`~ampt_cli.errors.InputError` unless ``pairs`` has one LO,HI pair per pose coordinate."""
    s = _spec(kind) if pairs is not None else None
    if s is None:
        return
    if len(pairs) != s.n_pose:
        raise InputError(pairs_message(option, kind, len(pairs)))
