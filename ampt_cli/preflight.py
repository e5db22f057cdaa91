"""Checks a run needs before tracking, shared by ``ampt track`` and ``ampt config check``.

``config check`` must refuse whatever ``track`` would refuse, so both call
the same functions: the configuration's validation (``load_config``), the
assemblability check below, and, given a log, the reading of the recording
and the building of the tracker's inputs (:func:`ampt_cli.pipeline.prepare_run`,
which calls :func:`check_assemblable`).

Assemblability: the robot's spec may say why no pose can be assembled with
any geometry of ``[robot.geometry]`` (``workspace_problem``: the five-bar's
legs must be able to meet somewhere, ``robots/fivebar/spec.py``), and the
initial pose box must reach the workspace (the model's ``in_workspace``: a
five-bar leg reaches only the annulus |l_i1 - l_i2| <= |P - A_i| <= l_i1 + l_i2).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ampt_cli.config import Config
from ampt_cli.errors import ConfigError
from ampt_cli.interval import Interval

__all__ = ["check_assemblable", "check_robot_model", "Preflight", "preflight"]


def _latest_origin(cfg: Config, *table: str) -> str:
    """The file that last changed a key of ``table``: where a broken combination was made."""
    order = cfg.source.split(" + ")
    keys = getattr(cfg.robot, table[-1]) if table[0] == "robot" else {}
    labels = {cfg.origin(*table, k) for k in keys} or {cfg.origin(*table)}
    return max(labels, key=lambda lab: order.index(lab) if lab in order else -1)


def check_assemblable(cfg: Config, robot: Any, x_box: Interval, x_label: str | None = None) -> None:
    """Refuse a geometry without workspace, and an initial pose box out of every leg's reach.

    ``x_label`` names where the box came from when not from the configuration
    (``"--x0"``).

    Raises
    ------
    ConfigError
        One line naming ``robot.geometry`` or ``initial.pose`` and the file it
        came from.
    """
    from ampt_cli.robots.registry import spec

    hook = spec(cfg.robot.kind).workspace_problem  # the robot's own test (robots/<name>/spec.py), if any
    problem = None if hook is None else hook(cfg.robot.geometry)
    if problem is not None:
        raise ConfigError(f"{_latest_origin(cfg, 'robot', 'geometry')}: robot.geometry: {problem}")
    inside = getattr(robot, "in_workspace", None)
    params = getattr(robot, "params", None)
    if inside is None or params is None:
        return
    if not bool(inside(x_box, params)):
        box = ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in zip(x_box.lo, x_box.hi))
        origin = cfg.origin("initial", "pose")  # a file, or the option that gave it (--x0)
        where = x_label if x_label is not None else origin if origin.startswith("--") else f"{origin}: initial.pose"
        raise ConfigError(
            f"{where}: the box {box} m is out of reach of a leg for every "
            "geometry of robot.geometry (expected a pose box the robot can reach, around its start pose)"
        )


def check_robot_model(cfg: Config) -> int:
    """The configured robot checked on numbers (``robots/check.py``) near the centre of the start box.

    ``ampt config check`` runs it (a plugin's wrong shapes or equations that
    disagree with its loop closure get one line); returns how many poses were
    checked.
    """
    from ampt_cli.robots import make_robot
    from ampt_cli.robots.check import check_robot

    pose = [0.5 * (lo + hi) for lo, hi in cfg.initial.pose]
    return check_robot(cfg.robot.kind, make_robot(cfg.robot), pose)


@dataclass(frozen=True)
class Preflight:
    """What ``config check --log`` learnt: the configuration and, given a log, the recording."""

    config: Config
    recording: Any = None  # ampt_cli.io.Recording

    def to_dict(self) -> dict[str, Any]:
        rec = self.recording
        if rec is None:
            return {}
        return {
            "log": rec.path,
            "format": rec.format,
            "samples": int(len(rec.time)),
            "period": rec.period,
            "gaps": [list(g) for g in rec.gaps],
            "warnings": [*self.config.warnings, *rec.warnings],
        }


def preflight(config: str | Path, log: str | Path | None = None, overrides: dict | None = None) -> Preflight:
    """Everything ``ampt track LOG`` checks before its first step, without tracking.

    Without ``log``: the configuration (validation and assemblability with
    its own initial box).  With ``log``: the log must exist; the
    configuration gets the log's overlay; the recording is read and the
    tracker's inputs are built exactly as ``track`` builds them.

    Raises
    ------
    AmptError
        The first problem, as one line.
    """
    from ampt_cli.config import config_for_log, load_config
    from ampt_cli.io import read_recording
    from ampt_cli.pipeline import _box, need_log_file, prepare_run
    from ampt_cli.robots import make_robot

    if log is None:
        cfg = load_config(config, overrides=overrides)
        robot = make_robot(cfg.robot)
        check_assemblable(cfg, robot, _box(cfg.initial.pose, "initial.pose", cfg.origin("initial", "pose")))
        return Preflight(cfg)
    need_log_file(Path(log))
    cfg = config_for_log(config, log, overrides)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder, tau_max=robot.tau_max)
    spec = prepare_run(rec, cfg, robot)
    _check_first_sample(str(log), spec, rec, robot)
    return Preflight(cfg, rec)


def _check_first_sample(log: str, spec: Any, rec: Any, robot: Any) -> None:
    """Refuse an initial pose box that provably holds no pose fitting the first joint sample.

    One forward-backward pass of the loop closure (``hc4_lce``) over the
    whole box: an empty result is a proof, so nothing ``track`` would accept
    is refused (``track`` finds the same with its full contraction at step 0).
    """
    import numpy as np

    from ampt_cli.pipeline import initial_box_message

    contract = getattr(robot, "hc4_lce", None)
    if contract is None:
        return
    x = contract(spec.x0, spec.q0, robot.params)
    if np.all(np.isnan(x.lo)):
        from ampt_cli.errors import InputError

        raise InputError(initial_box_message(log, spec, rec))
