"""Compile (or load) robots' kernels ahead of time: ``ampt warmup``.

numba compiles a robot's kernels on their first run on a machine and keeps
them in its disk cache (``tracker/jit_cache.py``); a new machine, a new ampt
or a new numba starts from an empty cache.  :func:`warm_robots` makes the
kernels ready for the given robots without a recording: the argument types
of a track depend on the robot only, so a robot built from placeholder boxes
compiles the very entries a real configuration loads.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from ampt_cli.robots import ROBOTS
from ampt_cli.tracker.compiled import compiled_kernels, warm_up
from ampt_cli.tracker.jit_cache import cache_folder, cached
from ampt_cli.tracker.run import TrackOptions

__all__ = ["warm_robots", "load_kernels", "KernelLoad"]


def placeholder_robot(kind: str):
    """A robot of ``kind`` on placeholder boxes: enough to compile its kernels, nothing to track with."""
    cls = ROBOTS[kind]
    eqs = cls.EQUATIONS_MODULE
    geometry = {n: (1.0, 1.0) for n in eqs.PARAM_NAMES}
    dynamics = {n: (1.0, 1.0) for n in eqs.DYN_NAMES}
    return cls(geometry, dynamics, (1.0, 1.0))


def warm_robots(kinds, parallel: bool = False, notice=None) -> list:
    """:func:`load_kernels` for each robot of ``kinds``; their ``KernelLoad``, in order."""
    loads = []
    for kind in kinds:
        robot = placeholder_robot(kind)
        options = TrackOptions(pose_split=(1,) * robot.n_pose)
        loads.append(load_kernels(robot, options, parallel=parallel, notice=notice))
    return loads


@dataclass
class KernelLoad:
    """How a robot's kernels were made ready: ``compiled`` (a cache miss) or loaded, in ``seconds``."""

    robot: str
    compiled: bool
    seconds: float
    where: str


def _suffix(hooks) -> str:
    return hooks.__name__.rsplit(".", 1)[-1]


def load_kernels(robot, options, parallel: bool = False, notice=None) -> KernelLoad:
    """``compiled.warm_up``, timed, telling ``notice`` first when the kernels are not in numba's cache.

    ``notice`` (or None) has ``start(robot_label, estimate_s)`` and
    ``stop(robot_label, seconds, where, ok)`` (``cli/jit_notice.py``): a
    compile takes tens of seconds, once per machine, ampt and numba version,
    and must not look like a hang.  The cache miss is read from numba's index
    files (``jit_cache.cached``), before anything is loaded.
    """
    t0 = time.perf_counter()
    hooks = robot.compiled_hooks
    kern = compiled_kernels(hooks)
    entries = [kern["track_entry"], hooks.hook_param_cells]
    if parallel:
        entries.append(kern["track_chunk_parallel"])
    cold = not cached(entries)
    spec = getattr(robot, "SPEC", None)  # the label and the compile estimate come from the robot's spec
    label = spec.label if spec is not None else _suffix(hooks)
    where = cache_folder(kern["track_entry"])
    if cold and notice is not None:
        notice.start(label, spec.compile_estimate_s if spec is not None else 60.0)
    ok = False
    try:
        warm_up(robot, options, parallel=parallel)
        ok = True
    finally:
        seconds = time.perf_counter() - t0
        if cold and notice is not None:
            notice.stop(label, seconds, where, ok)
    return KernelLoad(robot=label, compiled=cold, seconds=seconds, where=where)
