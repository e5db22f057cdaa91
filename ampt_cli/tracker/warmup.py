"""Compile (or load) robots' kernels ahead of time: ``ampt warmup``.

numba compiles a robot's kernels on their first run on a machine and keeps
them in its disk cache (``tracker/jit_cache.py``); a new machine, a new ampt
or a new numba starts from an empty cache.  :func:`warm_robots` makes the
kernels ready for the given robots without a recording: the argument types
of a track depend on the robot only, so a robot built from placeholder boxes
compiles the very entries a real configuration loads.
"""

from __future__ import annotations

__all__ = ["warm_robots", "ROBOT_KINDS"]

ROBOT_KINDS = ("fivebar", "3rpr")
"""The config keys (``[robot] kind``) of the robots with compiled kernels."""
ROBOT_LABELS = {"fivebar": "five-bar", "rpr3": "3-RPR"}
"""The robot's name in messages, by the suffix of its compiled functions."""
COMPILE_ESTIMATE_S = {"fivebar": 40, "rpr3": 55}
"""A compile from an empty cache on the 2-core development machine, idle (bench/README.md: 40 and 53 s),
for the message.  Kept here, not beside the kernels: a change to their sources
flushes numba's cache."""


def placeholder_robot(kind: str):
    """A robot of ``kind`` on placeholder boxes: enough to compile its kernels, nothing to track with."""
    from ampt_cli.robots import ROBOTS

    cls = ROBOTS[kind]
    eqs = cls.EQUATIONS_MODULE
    geometry = {n: (1.0, 1.0) for n in eqs.PARAM_NAMES}
    dynamics = {n: (1.0, 1.0) for n in eqs.DYN_NAMES}
    return cls(geometry, dynamics, (1.0, 1.0))


def warm_robots(kinds, parallel: bool = False, notice=None) -> list:
    """``tracker.compiled.load_kernels`` for each robot of ``kinds``; their ``KernelLoad``, in order."""
    from ampt_cli.tracker.compiled import load_kernels
    from ampt_cli.tracker.run import TrackOptions

    loads = []
    for kind in kinds:
        robot = placeholder_robot(kind)
        options = TrackOptions(pose_split=(1,) * robot.n_pose)
        loads.append(load_kernels(robot, options, parallel=parallel, notice=notice))
    return loads
