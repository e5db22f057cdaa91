"""The pose of each robot kind, by name: the one place that checks a start box's size.

``--x0`` / ``--v0`` (every verb that tracks), ``[initial] pose`` /
``velocity`` of a file or an overlay and the library's ``x0`` / ``v0``
arguments are all checked here, so that a box of the wrong size gets the
same one line wherever it came from: which option or file, how many LO,HI
pairs the robot needs and the names of its pose coordinates.  A box that
fits the other built-in robot says so, and names that robot's
configuration (a 3-RPR log tracked with the DexTAR configuration).
"""

from __future__ import annotations

from collections.abc import Sequence

from ampt_cli.errors import InputError

__all__ = ["POSE_NAMES", "ROBOT_NAMES", "ROBOT_CONFIGS", "LOG_COLUMNS", "robot_of_columns", "other_robot_hint", "pairs_message", "check_pairs", "robot_fitting"]

POSE_NAMES: dict[str, tuple[str, ...]] = {"fivebar": ("x", "y"), "3rpr": ("x", "y", "phi")}
"""The pose coordinates of each robot kind, in order (m, m, rad)."""

ROBOT_NAMES: dict[str, str] = {"fivebar": "five-bar", "3rpr": "3-RPR"}
ROBOT_CONFIGS: dict[str, str] = {"fivebar": "configs/dextar.toml", "3rpr": "configs/3rpr.toml"}
"""The shipped configuration of each robot kind."""

LOG_COLUMNS: dict[str, tuple[str, ...]] = {
    "fivebar": ("q1", "q2", "tau1", "tau2"),
    "3rpr": ("rho1", "rho2", "rho3", "f1", "f2", "f3"),
}
"""The joint and effort columns of each robot's logs in its shipped configuration (``[log]``)."""


def robot_of_columns(names, wanted=()) -> str | None:
    """The robot kind whose shipped ``[log]`` columns are all among ``names`` (and are not ``wanted``)."""
    have = {str(n).strip().casefold() for n in names}
    want = {str(n).strip().casefold() for n in wanted}
    for kind, cols in LOG_COLUMNS.items():
        if {c.casefold() for c in cols} <= have and not {c.casefold() for c in cols} <= want:
            return kind
    return None


def other_robot_hint(names, wanted=()) -> str:
    """``"; these are the columns of a 3-RPR log (expected --config configs/3rpr.toml)"``, or ``""``."""
    kind = robot_of_columns(names, wanted)
    if kind is None:
        return ""
    return (f"; the log's columns ({', '.join(LOG_COLUMNS[kind])}) fit another robot, the {ROBOT_NAMES[kind]}: "
            f"track it with --config {ROBOT_CONFIGS[kind]}")


def robot_fitting(n: int, kind: str) -> str | None:
    """The other robot kind whose pose has ``n`` coordinates (``None`` if none does)."""
    return next((k for k, names in POSE_NAMES.items() if k != kind and len(names) == n), None)


def pairs_message(option: str, kind: str, got: int) -> str:
    """``--x0: expected 3 LO,HI pairs (x, y, phi) for the 3-RPR, got 2`` (and the robot it fits, if any)."""
    names = POSE_NAMES.get(kind)
    robot = ROBOT_NAMES.get(kind, kind)
    if names is None:
        return f"{option}: {got} LO,HI pairs do not fit the robot {kind!r}"
    return f"{option}: expected {len(names)} LO,HI pairs ({', '.join(names)}) for the {robot}, got {got}"


def check_pairs(pairs: Sequence | None, option: str, kind: str) -> None:
    """Raise :class:`~ampt_cli.errors.InputError` unless ``pairs`` has one LO,HI pair per pose coordinate."""
    if pairs is None or kind not in POSE_NAMES:
        return
    if len(pairs) != len(POSE_NAMES[kind]):
        raise InputError(pairs_message(option, kind, len(pairs)))
