"""The whole pipeline for one or many recordings (the library twin of ``ampt track``).

log + config reading → joint enclosures → robot model → tracker → reports.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ampt_cli import __version__
from ampt_cli.config import Config, config_for_log
from ampt_cli.errors import ConfigError, InputError
from ampt_cli.interval import Interval, width
from ampt_cli.io import Recording, log_stem, read_recording
from ampt_cli.joints import DomainSource, encoder_error_for, torque_bound
from ampt_cli.robots import make_robot
from ampt_cli.tracker import RunOutcome, RunSpec, TrackOptions, track_batch
from ampt_cli.tracker.verdict import BOTH_MODES

__all__ = ["TrackResult", "prepare_run", "track_log", "summary_of", "joint_accel_torque_percent", "need_log_file"]


@dataclass
class TrackResult:
    """Outcome of ``ampt track`` on one recording."""

    log: str
    outcome: RunOutcome
    summary: dict[str, Any]
    files: dict[str, str] = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        return self.outcome.verdict

    def to_dict(self) -> dict[str, Any]:
        return {**self.summary, "files": self.files}


def _box(bounds, what: str, source: str) -> Interval:
    lo = np.array([b[0] for b in bounds], dtype=np.float64)
    hi = np.array([b[1] for b in bounds], dtype=np.float64)
    if not np.all(lo <= hi):
        raise InputError(f"{source}: {what}: a lower bound exceeds its upper bound")
    return Interval(lo, hi)


def joint_accel_torque_percent(cfg: Config, robot) -> list[float]:
    """ZZ·εq̈ in % of τmax per joint: what the joint-acceleration error alone adds to ετ."""
    e = encoder_error_for(cfg.encoder)
    ts = cfg.sampling.period[1]
    eps_qdd = 2.0 * float(width(e)) / ts**2
    return [float(z * eps_qdd / robot.tau_max * 100.0) for z in robot.zz]


def prepare_run(
    rec: Recording,
    cfg: Config,
    robot,
    name: str | None = None,
    tau_percent: float | None = None,
    x0: Sequence[tuple[float, float]] | None = None,
    v0: Sequence[tuple[float, float]] | None = None,
) -> RunSpec:
    """The tracker's input for one recording and one torque bound."""
    if cfg.tracker.decimation != 1:
        raise ConfigError(
            f"{cfg.source}: tracker.decimation: only 1 is supported "
            "(tracking every n-th sample breaks the well-sampled hypothesis of eqs. 34-35)"
        )
    tau_percent = cfg.uncertainty.torque_percent if tau_percent is None else float(tau_percent)
    if not (math.isfinite(tau_percent) and tau_percent >= 0):  # inf, nan and negatives alike
        raise InputError(f"--tau: {tau_percent} is not a finite percentage >= 0 (expected e.g. 10)")
    e = encoder_error_for(cfg.encoder)
    eps_tau = torque_bound(tau_percent, robot.tau_max)
    if len(rec.time) < 4:
        raise InputError(f"{rec.path}: {len(rec.time)} samples: the tracker needs at least 4")
    dom = DomainSource(rec.time, rec.q, rec.tau, e, eps_tau, cfg.uncertainty.torque_window,
                       gaps=rec.gaps, period=float(cfg.sampling.period[1]))  # wider domains across dropped samples
    q0 = Interval(rec.q[0]) + e
    from ampt_cli.config.poses import check_pairs

    check_pairs(x0, "x0", cfg.robot.kind)  # the library's arguments: the options' check (config/poses.py)
    check_pairs(v0, "v0", cfg.robot.kind)
    x_box = _box(x0 if x0 is not None else cfg.initial.pose, "initial.pose", cfg.source)
    v_box = _box(v0 if v0 is not None else cfg.initial.velocity, "initial.velocity", cfg.source)
    from ampt_cli.preflight import check_assemblable  # shared with `config check`

    check_assemblable(cfg, robot, x_box, "--x0" if x0 is not None else None)
    return RunSpec(
        name=name or log_stem(rec.path),  # run7.csv.gz -> run7
        domains=dom,
        q0=q0,
        x0=x_box,
        v0=v_box,
        tau_percent=tau_percent,
        platform_force=float(cfg.uncertainty.platform_force[1]),
        platform_moment=float(cfg.uncertainty.platform_moment[1]),
    )


def initial_box_message(log: str, spec: RunSpec, rec: Recording) -> str:
    """The one line for an initial box that no pose of the first joint sample fits."""
    box = ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in zip(spec.x0.lo, spec.x0.hi))
    q = ", ".join(f"{v:.6g}" for v in rec.q[0])
    return (
        f"{log}: the initial pose box {box} m holds no pose consistent with the first joint sample "
        f"q = ({q}) rad (expected [initial] pose, the log's overlay or --x0 to contain the start pose)"
    )


def certificate_warnings(outcome: RunOutcome) -> list[str]:
    """What a success rests on, when the other assembly mode was ruled out by the dynamic model.

    Set tracking drops a branch whose acceleration enclosure is empty.  Under
    the stated bounds that branch held no true state; if the model error
    exceeds them, the dropped branch may have been the true one (the one-box
    tracker would have ended ``empty``).  The user is told when the
    certificate depends on such a refutation.
    """
    if outcome.verdict != "success":
        return []
    other = [r for r in outcome.refutations if r["cause"] == "dynamics" and r["mode"] == -outcome.final_mode]
    if not other:
        return []
    first = other[0]
    return [
        f"the other assembly mode ({-outcome.final_mode:+d}) was refuted by the dynamic model "
        f"({sum(r['boxes'] for r in other)} box(es), first at step {first['step']}, t = {first['time']:.3f} s): "
        "the certificate holds only if the torque and platform-force errors stay within the stated bounds"
    ]


def summary_of(outcome: RunOutcome, cfg: Config, robot, rec: Recording, seconds: float,
               kernels=None) -> dict[str, Any]:
    """The ``summary.json`` content (keys documented in docs/tracker.md).

    ``seconds``: the tracking loop alone; ``kernels``: the ``KernelLoad`` of
    the compiled kernels made ready before it (a compile on a cache miss, else
    a load from numba's cache), or None (the numpy reference, a baseline).
    """
    from ampt_cli.robots.base import effort_unit

    d = outcome.to_dict()
    warnings = [*cfg.warnings, *rec.warnings, *certificate_warnings(outcome)]
    forces = effort_unit(robot) == "N"  # prismatic actuators: ετ is a force
    if robot.n_pose > 2:  # a rotating platform: its moment bound too
        d["platform_moment"] = float(cfg.uncertainty.platform_moment[1])
    d.update(
        {
            "log": rec.path,
            "config": cfg.source,
            "config_hash": cfg.raw_hash,
            "eps_tau_N" if forces else "eps_tau_Nm": float(torque_bound(outcome.tau_percent, robot.tau_max).hi),
            "joint_accel_torque_percent": joint_accel_torque_percent(cfg, robot),
            "warnings": warnings,
            "timing": {
                "steps": outcome.steps,
                "seconds": seconds,
                "track_s": seconds,
                "compile_s": kernels.seconds if kernels is not None and kernels.compiled else 0.0,
                "load_s": kernels.seconds if kernels is not None and not kernels.compiled else 0.0,
                "ms_per_step": 1000.0 * seconds / outcome.steps if outcome.steps else None,
            },
            "versions": {
                "ampt": __version__,
                "python": platform.python_version(),
                "numpy": np.__version__,
            },
        }
    )
    joints = getattr(rec, "q", None)  # a stream's recording keeps no joint history: no limit there
    if joints is not None and d.get("verdict") == "diverged" and str(d.get("reason", "")).startswith(BOTH_MODES):
        from ampt_cli.tracker.limit import tracker_limit

        # undecidable or missed: a hint, never a verdict
        d["limit"] = tracker_limit(robot, joints, float(rec.period), float(cfg.uncertainty.platform_force[1]))
    return d


def need_log_file(log: Path) -> None:
    """A one-line error unless ``log`` is an existing file."""
    if log.is_dir():
        raise InputError(f"{log}: is a folder, expected a recording file (.csv, .parquet, .mat)")
    if not log.is_file():  # before the reader, whose open() would raise a bare OSError
        raise InputError(f"{log}: no such recording file")


def track_log(
    log_path: str | Path,
    config_path: str | Path,
    *,
    tau_percent: float | None = None,
    x0=None,
    v0=None,
    overrides: dict | None = None,
    log_overrides: dict | None = None,
    out_dir: str | Path | None = None,
    fmt: str = "parquet",
    plot: bool = False,
    progress=None,
    method: str = "dynamics",
    backend: str = "auto",
    dpi: int = 110,
    plot_format: str = "png",
    on_compile=None,
) -> TrackResult:
    """Track one recording and write its reports (when ``out_dir`` is given).

    ``method`` (``ampt track --method``; ``tracker.baselines.METHODS``) is
    ``dynamics`` (the paper's Algorithm 1, set tracking by default), the
    interval baselines ``vmax`` / ``amax``, whose bounds come from
    ``[baselines]``, or ``newton`` (point Newton, no certificate).  With
    ``out_dir`` the per-step rows go to the table as they are made (bounded
    memory on long recordings), and appear under the final name only when
    the run is complete.  ``backend`` is ``TrackOptions.backend`` (``auto``:
    the robot's compiled kernel when it has one; ``numpy``: the reference).
    With ``plot``, the figures are written as ``plot_format`` (png, pdf,
    svg) at ``dpi``.  The compiled kernels are made ready before the
    tracking starts (``tracker.warmup.load_kernels``), timed apart;
    ``on_compile`` is told when that is a compile (``cli/jit_notice.py``).
    """
    from ampt_cli.report import StepWriter, finish_reports
    from ampt_cli.report.outdir import claim
    from ampt_cli.tracker.baselines import METHODS

    if method not in METHODS:
        raise InputError(f"--method: {method!r} is not a method (expected one of: {', '.join(METHODS)})")
    need_log_file(Path(log_path))
    if plot:
        from ampt_cli.report.plots import check_figure_options

        check_figure_options(dpi, plot_format)
    cfg = config_for_log(config_path, log_path, overrides)
    figures = {"dpi": dpi, "fmt": plot_format}
    if method == "newton":
        robot = make_robot(cfg.robot)
        rec = read_recording(log_path, cfg.log, cfg.sampling, cfg.encoder, log_overrides, tau_max=robot.tau_max)
        spec = prepare_run(rec, cfg, robot, tau_percent=tau_percent, x0=x0, v0=v0)
        return _track_newton_log(log_path, cfg, robot, rec, spec, out_dir, fmt, plot, figures)
    robot = make_robot(cfg.robot)
    rec = read_recording(log_path, cfg.log, cfg.sampling, cfg.encoder, log_overrides, tau_max=robot.tau_max)
    spec = prepare_run(rec, cfg, robot, tau_percent=tau_percent, x0=x0, v0=v0)
    bounds = {"vmax": float(cfg.baselines.vmax[1]), "amax": float(cfg.baselines.amax[1])}
    options = dataclasses.replace(
        TrackOptions.from_settings(cfg.tracker, robot.param_names), method=method, backend=backend, **bounds
    )
    if fmt not in ("parquet", "csv"):
        raise InputError(f"--format: {fmt!r} is not a table format (expected parquet or csv)")
    with contextlib.ExitStack() as stack:
        sink = restart = None
        if out_dir is not None:
            out_dir = Path(out_dir)
            folder = claim(out_dir, "track")  # the previous run's files go when this one is written
            steps_path = out_dir / f"steps.{fmt}"
            boxes_path = out_dir / f"union.{fmt}"
            from ampt_cli.robots.base import pose_names

            writer = stack.enter_context(StepWriter(steps_path, fmt, boxes_path=boxes_path,
                                                    pose_names=pose_names(robot)))
            sink = lambda _i, rows: writer.add(rows)  # noqa: E731
            restart = lambda _i: writer.restart()  # noqa: E731  (a run tracked again: tracker/refine.py)
        kernels = None
        if method == "dynamics":
            from ampt_cli.tracker.run import _compiled_hooks

            if _compiled_hooks(robot, options) is not None:
                from ampt_cli.tracker.warmup import load_kernels

                kernels = load_kernels(robot, options, notice=on_compile)
        t0 = time.perf_counter()
        (outcome,) = track_batch(robot, [spec], options, on_steps=sink, progress=progress,
                                 keep_boxes=out_dir is not None, on_restart=restart)
        seconds = time.perf_counter() - t0
        if outcome.verdict == "empty" and outcome.stop_step == 0:
            raise InputError(initial_box_message(str(log_path), spec, rec))
    summary = summary_of(outcome, cfg, robot, rec, seconds, kernels)
    summary["method"] = method
    if method in bounds:
        summary[method] = bounds[method]
    result = TrackResult(log=str(log_path), outcome=outcome, summary=summary)
    if out_dir is not None:
        figures.update(log_path=log_path, success_width=options.success_width,
                       diverged_width=options.diverged_width)
        result.files = finish_reports(out_dir, steps_path, summary, robot, outcome.name, plot=plot, boxes=boxes_path,
                                      plot_options=figures)
        folder.commit(result.files.values())
    return result


def _track_newton_log(log_path, cfg, robot, rec, spec, out_dir, fmt, plot, figures=None) -> TrackResult:
    from ampt_cli.report import atomic_path, write_json
    from ampt_cli.report.outdir import claim
    from ampt_cli.tracker.newton_point import track_newton

    t0 = time.perf_counter()
    outcome = track_newton(robot, rec.time, rec.q, 0.5 * (spec.x0.lo + spec.x0.hi), name=spec.name)
    seconds = time.perf_counter() - t0
    summary = {
        **outcome.to_dict(),
        "method": "newton",
        "geometry": "nominal",
        "log": rec.path,
        "config": cfg.source,
        "config_hash": cfg.raw_hash,
        "warnings": [*cfg.warnings, *rec.warnings],
        "timing": {"steps": outcome.steps, "seconds": seconds},
        "versions": {"ampt": __version__},
    }
    result = TrackResult(log=str(log_path), outcome=outcome, summary=summary)  # type: ignore[arg-type]
    if out_dir is None:
        return result
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    out = Path(out_dir)
    folder = claim(out, "track")
    steps = out / f"steps.{fmt}"
    table = pa.Table.from_pylist(outcome.rows)
    with atomic_path(steps) as tmp:
        (pq.write_table if fmt == "parquet" else pacsv.write_csv)(table, str(tmp))
    files = {"steps": str(steps)}
    if plot:
        from ampt_cli.report.compare_plot import plot_tracks

        from ampt_cli.truth import load_truth

        figures = figures or {}
        files["track"] = plot_tracks(
            out / f"track.{figures.get('fmt', 'png')}", [("newton", outcome.rows, False)], robot, spec.name,
            load_truth(log_path), dpi=figures.get("dpi", 110),
        )
    files["summary"] = str(out / "summary.json")
    write_json(out / "summary.json", {**summary, "files": files})
    folder.commit(files.values())
    result.files = files
    return result
