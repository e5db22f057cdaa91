"""The tracker fed one sample at a time: the engine of ``ampt stream``, and a library API.

>>> tracker = OnlineTracker.from_config("configs/dextar.toml", tau_percent=10)   # doctest: +SKIP
>>> for t, q, tau in samples:                                                  # doctest: +SKIP
...     for step in tracker.push(t, q, tau):
...         print(step["step"], step["mode"])
>>> summary = tracker.close()                                                  # doctest: +SKIP

(docs/stream.md has the example that runs as a doctest.)

The engine is the batch tracker's compiled kernel (``tracker/compiled.py``,
set tracking included) advanced a few steps at a time, and the step domains
are those of ``joints/domains.py`` computed on a sliding window of samples,
so a recording pushed sample by sample gives exactly the per-step boxes and
the verdict of ``ampt track`` on the same file.

**Latency.**  Step k (samples k-1 -> k) needs the joint rates' central
differences up to sample k+1, hence q(k+2), and the torques up to sample
k + w (``[uncertainty] torque_window``): a step is tracked when sample
k + max(2, w) arrives, two samples after its end with the default window.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ampt_cli.errors import InputError

__all__ = ["OnlineTracker", "StreamRecording", "StreamBreak", "StreamFatal"]


class StreamFatal(InputError):
    """Input the stream cannot start from (the initial box holds no pose of the first sample)."""


class StreamBreak(InputError):
    """A sample after which no step can be enclosed soundly (an interval that is no whole number of
    periods, or a gap longer than ``sampling.max_gap``): the stream ends at the sample before it."""


@dataclass
class StreamRecording:
    """What ``pipeline.summary_of`` reads of a recording, for a stream."""

    path: str
    warnings: list[str] = field(default_factory=list)


class OnlineTracker:
    """Set tracking of one run, fed sample by sample.

    Parameters
    ----------
    config : Config
        A validated configuration (``config.load_config``).
    x0, v0 : sequence of (lo, hi), optional
        Initial pose (m) and velocity (m/s) boxes; default the config's ``[initial]``.
    tau_percent : float, optional
        ετ in % of τmax; default the config's.
    name : str
        The run's name in the rows and the summary.
    keep_rows : bool
        Keep every step row in memory (``rows``) as well as returning it.
    """

    def __init__(self, config, *, x0=None, v0=None, tau_percent=None, name: str = "stream", keep_rows: bool = False,
                 source: str = "<stream>", keep_boxes: bool = True):
        from ampt_cli.joints import encoder_error_for, torque_bound
        from ampt_cli.pipeline import _box
        from ampt_cli.robots import make_robot
        from ampt_cli.tracker import RunOutcome, TrackOptions

        cfg = config
        if cfg.tracker.decimation != 1:
            raise InputError(f"{cfg.source}: tracker.decimation: only 1 is supported")
        self.cfg = cfg
        self.robot = make_robot(cfg.robot)
        if getattr(self.robot, "compiled_hooks", None) is None:
            raise InputError(f"{cfg.source}: robot.kind {cfg.robot.kind!r}: the online tracker needs the robot's compiled kernel")
        self.options = TrackOptions.from_settings(cfg.tracker, self.robot.param_names)
        self.tau_percent = cfg.uncertainty.torque_percent if tau_percent is None else float(tau_percent)
        if not (np.isfinite(self.tau_percent) and self.tau_percent >= 0):
            raise InputError(f"--tau: {tau_percent} is not a finite percentage >= 0")
        self.e = encoder_error_for(cfg.encoder)
        self.eps_tau = torque_bound(self.tau_percent, self.robot.tau_max)
        self.window = int(cfg.uncertainty.torque_window)
        self.lookahead = max(2, self.window)  # samples after a step's end before it can be tracked
        self.history = max(3, self.window)  # samples before a step's start its domains need
        from ampt_cli.config.poses import check_pairs

        check_pairs(x0, "x0", cfg.robot.kind)  # the options' check (config/poses.py)
        check_pairs(v0, "v0", cfg.robot.kind)
        self.x0 = _box(x0 if x0 is not None else cfg.initial.pose, "initial.pose", cfg.source)
        self.v0 = _box(v0 if v0 is not None else cfg.initial.velocity, "initial.velocity", cfg.source)
        self.name = name
        self.source = source
        self.keep_rows = keep_rows
        self.keep_boxes = keep_boxes
        self.rows: list[dict] = []
        self.outcome = RunOutcome(name=name, tau_percent=self.tau_percent,
                                  platform_force=float(cfg.uncertainty.platform_force[1]), keep_rows=False)
        self.recording = StreamRecording(path=source)
        m = self.robot.n_joint
        self._cap = 256
        self._t = np.empty(self._cap)
        self._q = np.empty((self._cap, m))
        self._tau = np.empty((self._cap, m))
        self._nb = 0  # buffered samples
        self._g0 = 0  # global index of the first buffered sample
        self._next = 1  # next step to track (1-based: step k goes from sample k-1 to k)
        self._batch = None
        self._status = np.zeros(1, np.int64)
        self._new: list[dict] = []
        self._closed = False
        self._t0 = None
        self.seconds = 0.0  # time spent tracking (kernel and bookkeeping)
        self.period = 0.5 * (cfg.sampling.period[0] + cfg.sampling.period[1])
        self.period_hi = float(cfg.sampling.period[1])
        self.tolerance = float(cfg.sampling.jitter_tolerance)
        self.max_gap = int(getattr(cfg.sampling, "max_gap", 1))
        self.max_speed = float(getattr(cfg.log, "max_joint_speed", np.inf))
        self.gaps: list[tuple[int, int]] = []  # (global sample index, samples missing before it)
        from ampt_cli.robots.base import pose_names

        self._names = pose_names(self.robot)
        self._n_changes = 0  # mode changes already announced on a record
        self._read: dict[int, float] = {}  # global sample index -> when it was read (perf_counter)

    @classmethod
    def from_config(cls, path, *, overrides: dict | None = None, **kwargs) -> "OnlineTracker":
        """Build from a TOML configuration file (``--set`` style ``overrides`` merged last)."""
        from ampt_cli.config import load_config

        return cls(load_config(path, overrides=overrides), source=kwargs.pop("source", "<stream>"), **kwargs)

    def warm_up(self) -> float:
        """Load (or compile) every kernel a step will call, before the first sample; returns the seconds taken.

        Without it the first sample pays the JIT load (about a second), while
        the samples behind it wait: a live source would see that second as
        latency and a UDP socket would drop what overflows its buffer.
        """
        from ampt_cli.interval.jit import rounds_to_nearest
        from ampt_cli.joints.domains_jit import step_domains
        from ampt_cli.tracker.compiled import warm_up

        start = _time.perf_counter()
        warm_up(self.robot, self.options)
        m = self.robot.n_joint
        n = 8  # a few samples of rest: the same argument types as _track_ready's call
        t = np.arange(n) * self.period
        q = np.zeros((n, m))
        out = np.empty((1, 2, 1 + 6 * m))
        step_domains(t, q, q.copy(), float(self.e.lo), float(self.e.hi), float(self.eps_tau.lo),
                     float(self.eps_tau.hi), self.window, 1, 2, rounds_to_nearest(), out)
        return _time.perf_counter() - start

    # -- feeding -------------------------------------------------------------------
    @property
    def samples(self) -> int:
        """Samples accepted so far."""
        return self._g0 + self._nb

    @property
    def finished(self) -> bool:
        """The run has its verdict (it stopped, or :meth:`close` was called)."""
        return self._closed or (self._batch is not None and not self._batch.running)

    def push(self, t: float, q: Sequence[float], tau: Sequence[float], read_at: float | None = None) -> list[dict]:
        """Add one sample (time s, joint angles rad, torques N·m); returns the rows of the steps it completed.

        A row has the columns of ``ampt track``'s ``steps`` table
        (``report.STEP_COLUMNS``), ``_boxes`` (every box of the union) and the
        keys of ``ampt stream``'s JSON lines (``stream.output.step_record``,
        the one builder of both): ``pose``, ``velocity`` (the union's hull),
        ``latency_ms`` (from ``read_at``, the ``time.perf_counter()`` at which
        the sample that completed the step was read, default: this call) and,
        on the step that certifies a mode change, ``mode_change``.
        Raises :class:`~ampt_cli.errors.InputError` for a sample that cannot
        follow the previous one (time not increasing, wrong number of values);
        the tracker is unchanged then, and the caller may go on with the next.
        """
        self._append(t, q, tau, _time.perf_counter() if read_at is None else read_at)
        if self.finished or self._batch is None:
            return []
        return self._track_ready(end=False)

    def _append(self, t, q, tau, read_at: float | None = None) -> None:
        """Check one sample and buffer it (the first one starts the run)."""
        if self._closed:
            raise InputError(f"{self.source}: the stream is closed")
        q = np.asarray(q, dtype=np.float64).reshape(-1)
        tau = np.asarray(tau, dtype=np.float64).reshape(-1)
        m = self.robot.n_joint
        if q.shape != (m,) or tau.shape != (m,):
            raise InputError(f"{self.source}: sample {self.samples}: {q.size} joint angle(s) and {tau.size} torque(s) "
                             f"(expected {m} of each)")
        t = float(t)
        if not (np.isfinite(t) and np.all(np.isfinite(q)) and np.all(np.isfinite(tau))):
            raise InputError(f"{self.source}: sample {self.samples}: a value is not a finite number")
        if self._nb and not t > self._t[self._nb - 1]:
            prev = self._t[self._nb - 1]
            how = "repeats" if t == prev else "goes back"
            raise InputError(f"{self.source}: sample {self.samples}: time {how} ({t:.9g} s after {prev:.9g} s): "
                             "expected strictly increasing time; sample skipped")
        if self._nb:
            self._check_interval(t, q)
        if self._nb == self._cap:
            self._grow()
        self._t[self._nb] = t
        self._q[self._nb] = q
        self._tau[self._nb] = tau
        self._read[self.samples] = _time.perf_counter() if read_at is None else read_at
        self._nb += 1
        if self._batch is None and not self.finished:
            self._start()

    def push_many(self, samples, read_at: Sequence[float] | None = None) -> tuple[list[dict], list[tuple[int, Exception]]]:
        """Add several samples (``(t, q, tau)`` each) and track what they complete in one call.

        ``read_at``: when each sample was read (``time.perf_counter()``; default: this call), for the rows'
        ``latency_ms``.

        Returns the rows of the completed steps and, per sample that could
        not be taken, ``(its position in samples, the InputError)``; a
        :class:`StreamBreak` stops at that sample and is raised after the
        samples before it were tracked.
        """
        bad: list[tuple[int, Exception]] = []
        brk = None
        now = _time.perf_counter()
        for i, (t, q, tau) in enumerate(samples):
            try:
                self._append(t, q, tau, now if read_at is None else read_at[i])
            except StreamFatal:
                raise
            except StreamBreak as exc:
                brk = exc
                break
            except InputError as exc:
                bad.append((i, exc))
        rows = [] if self.finished or self._batch is None else self._track_ready(end=False)
        if brk is not None:
            brk.rows = rows
            brk.bad = bad
            raise brk
        return rows, bad

    def close(self) -> dict:
        """End of the stream: track the steps left, give the verdict; returns the summary."""
        if not self._closed:
            if self._batch is not None and not self.finished:
                self._track_ready(end=True)
                if not self.finished:
                    self._batch.finish_open()
            self._closed = True
            self.outcome.finish()
        return self.summary()

    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` keys of ``ampt track`` for what was tracked so far."""
        from ampt_cli.pipeline import summary_of

        s = summary_of(self.outcome, self.cfg, self.robot, self.recording, self.seconds)
        s["method"] = "dynamics"
        s["samples"] = self.samples
        return s

    # -- inside --------------------------------------------------------------------
    def _check_interval(self, t: float, q: np.ndarray) -> None:
        """The checks ``read_recording`` makes on a file, for one more sample: period, gap, joint speed.

        The period is compared with the nominal one (``sampling.period``; a
        file's median is not known online), with ``sampling.jitter_tolerance``.
        """
        from ampt_cli.io.checks import GAP_SPACING

        prev_t, prev_q = self._t[self._nb - 1], self._q[self._nb - 1]
        dt = t - prev_t
        m = int(np.rint(dt / self.period)) if np.isfinite(dt / self.period) else 0
        whole = m >= 1 and abs(dt - m * self.period) <= self.tolerance * self.period
        i = self.samples
        if not whole or m > self.max_gap:
            hint = (f"; {m - 1} sample(s) missing: sampling.max_gap = {self.max_gap} accepts gaps of at most "
                    f"{self.max_gap} periods") if whole else ""
            raise StreamBreak(f"{self.source}: sample {i}: interval of {dt * 1000:.4g} ms after {prev_t:.9g} s is not "
                              f"the period {self.period * 1000:.4g} ms (± {self.tolerance:g}){hint}: the stream ends "
                              "at the sample before it")
        if m > 1 and self.gaps and i - self.gaps[-1][0] < GAP_SPACING:
            raise StreamBreak(f"{self.source}: sample {i}: a second gap within {GAP_SPACING} samples of the one at "
                              f"sample {self.gaps[-1][0]}: the stream ends at the sample before it")
        speeds = [abs(float(a) - float(b)) / dt for a, b in zip(q, prev_q)]
        if max(speeds) > self.max_speed:
            j = int(np.argmax(speeds))
            raise InputError(f"{self.source}: sample {i}, joint {j + 1}: jumps {q[j] - prev_q[j]:+.4g} in "
                             f"{dt * 1000:.4g} ms ({speeds[j]:.4g} per s, above log.max_joint_speed = {self.max_speed:g}): "
                             "a glitch, a counter wrap or a reset; sample skipped")
        if m > 1:
            self.gaps.append((i, m - 1))
            self.recording.warnings.append(f"{m - 1} sample(s) missing before sample {i} (t = {t:.6g} s): "
                                           "the steps around it have wider joint domains")

    def _start(self) -> None:
        from ampt_cli.interval import Interval
        from ampt_cli.tracker.compiled import CompiledRuns
        from ampt_cli.tracker.run import RunSpec

        q0 = Interval(self._q[0].copy()) + self.e
        spec = RunSpec(name=self.name, domains=None, q0=q0, x0=self.x0, v0=self.v0, tau_percent=self.tau_percent,
                       platform_force=float(self.cfg.uncertainty.platform_force[1]),
                       platform_moment=float(self.cfg.uncertainty.platform_moment[1]))
        self._batch = CompiledRuns(self.robot, [spec], self.options, [self.outcome], self._status, True,
                                   self._collect, self.keep_boxes, np.array([-1]))
        self._status = self._batch.status
        if self.outcome.verdict == "empty":
            from ampt_cli.pipeline import initial_box_message

            raise StreamFatal(initial_box_message(self.source, spec, _FirstSample(self._q[0].copy())))

    def _collect(self, _run: int, rows: list[dict]) -> None:
        self._new.extend(rows)

    def _track_ready(self, end: bool) -> list[dict]:
        """Track every step whose samples are all in (at the end: every step the samples allow)."""
        from ampt_cli.interval.jit import rounds_to_nearest
        from ampt_cli.joints.domains_jit import step_domains

        n = self.samples  # samples so far; the last one has global index n - 1
        last = n - 3 if end else n - 1 - self.lookahead  # the last step that can be tracked now
        if last < self._next:
            return []
        start = _time.perf_counter()
        g0, nb = self._g0, self._nb
        if self.gaps and not end:
            # the steps k in [i-2, i+2] around a gap before sample i are widened from the domains of the
            # steps k-1 .. k+2 (joints/gaps.py): they need the samples up to k + 4, two more than the others
            ready = n - 1 - (self.lookahead + 2)
            for i, _ in self.gaps:
                if i - 2 <= last and i + 2 >= self._next:
                    last = min(last, max(ready, i - 3))
            if last < self._next:
                return []
        touched = any(i - 2 <= last and i + 2 >= self._next for i, _ in self.gaps)
        near = [(i - g0, c) for i, c in self.gaps if i - g0 >= 1]
        nk = last - self._next + 1
        ndom = 1 + 6 * self.robot.n_joint
        out = np.empty((nk, 2, ndom))
        if touched:
            self._gap_domains(out, g0, nb, last, near)
        else:
            # the domains of joints/domains.py (compiled twin): windows clipped at the buffer's ends as at a
            # recording's; the buffer holds enough history before the first step and, but at the end,
            # enough samples after the last
            step_domains(self._t[:nb], self._q[:nb], self._tau[:nb], float(self.e.lo), float(self.e.hi),
                         float(self.eps_tau.lo), float(self.eps_tau.hi), self.window, self._next - g0, last - g0 + 1,
                         rounds_to_nearest(), out)
        times = self._t[self._next - g0: last - g0 + 1][None]
        self._new = []
        if end:
            self._batch.n_steps[0] = n - 3  # the last step takes its verdict in the kernel
        self._batch.advance(self._next - 1, out[None], times)
        self._next = last + 1
        self._trim()
        self.seconds += _time.perf_counter() - start
        rows, self._new = self._new, []
        self._records(rows)
        if self.keep_rows:
            self.rows.extend(rows)
        return rows

    def _records(self, rows: list[dict]) -> None:
        """The JSON-line keys of each row (``stream.output.step_record``): hull, latency, mode change."""
        from ampt_cli.stream.output import step_record

        mc = self.outcome.mode_changes
        n = self.samples
        now = _time.perf_counter()
        for row in rows:
            change = None
            if len(mc) > self._n_changes and row["step"] >= mc[self._n_changes]["step"]:  # certified on this step
                change = dict(mc[self._n_changes])
                self._n_changes += 1
            done_by = min(row["step"] + self.lookahead, n - 1)  # the sample that completed the step
            read = self._read.get(done_by, now)
            step_record(row, self._names, (now - read) * 1e3, change)
        for i in [i for i in self._read if i < self._next]:  # no later step is completed by these
            del self._read[i]

    def _gap_domains(self, out, g0, nb, last, near) -> None:
        """The numpy domains with the gap widening (``joints.gaps``), for a block that a gap touches."""
        from ampt_cli.joints import joint_domains

        dom = joint_domains(self._t[:nb], self._q[:nb], self._tau[:nb], self.e, self.eps_tau, self.window,
                            self._next - g0, last - g0 + 1, tuple(near), self.period_hi)
        fields = self._batch.hooks.DOMAIN_FIELDS
        out[:, 0] = np.concatenate([_col(getattr(dom, f).lo) for f in fields], axis=-1)
        out[:, 1] = np.concatenate([_col(getattr(dom, f).hi) for f in fields], axis=-1)

    def _grow(self) -> None:
        """Room for one more sample: drop the samples no future step needs, or enlarge the buffer."""
        drop = self._next - self.history - 1 - self._g0  # samples before the oldest one still needed
        if drop > 0:
            keep = self._nb - drop
            self._t[:keep] = self._t[drop: self._nb]
            self._q[:keep] = self._q[drop: self._nb]
            self._tau[:keep] = self._tau[drop: self._nb]
            self._nb = keep
            self._g0 += drop
            return
        self._cap *= 2  # the steps are behind the samples: keep them all
        for name in ("_t", "_q", "_tau"):
            old = getattr(self, name)
            new = np.empty((self._cap,) + old.shape[1:])
            new[: self._nb] = old[: self._nb]
            setattr(self, name, new)

    def _trim(self) -> None:
        """Nothing to do: the buffer drops old samples when it is full (``_grow``)."""


def _col(a: np.ndarray) -> np.ndarray:
    return a[:, None] if a.ndim == 1 else a


@dataclass
class _FirstSample:
    """What ``pipeline.initial_box_message`` reads of a recording."""

    q0: np.ndarray

    @property
    def q(self):
        return self.q0[None]
