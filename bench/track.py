"""Tracker speed: the numpy reference step against the compiled (fused) five-bar step.

Simulates a 2 s recording (500 steps of 4 ms: 0.9 s at rest, a perpendicular
crossing of the Type 2 locus at 0.779 m/s, 1 s at rest) and tracks it:

1. warm-up: importing numba and ``robots/fivebar_fused.py``, then the first
   kernel call (a JIT compile the first time on a machine, a load from the
   on-disk cache afterwards), apart from the timings below;
2. one run (ετ = 10 %) through ``track_batch`` with each backend: wall time
   per step (median, 95th percentile; step 1, which also holds the initial
   contraction, is left out) and its ratio to real time (4 ms per step);
3. a batch of 216 runs (the recording at 216 values of ετ from 4 to 25 %)
   through ``track_batch`` with the fused backend: the cost per run-step
   (the tracker's own per-row bookkeeping included), and the step function
   alone on inputs captured along that batch, numpy against fused (the numpy
   batch is timed on a few steps only: 500 of them would take ~5 minutes).

The targets are printed next to the figures: one run <= 1 ms per step, a
batch <= 50 µs per run-step.  ``--parallel`` also times the parallel kernel
(``prange`` over runs; its first compilation adds about a minute).

Run: ``.venv/bin/python bench/track.py`` (< 3 minutes).  The machine's load
average is printed: on a shared machine wall times move by 2x.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from ampt_cli.config import config_for_log, load_config  # noqa: E402
from ampt_cli.io import read_recording  # noqa: E402
from ampt_cli.pipeline import prepare_run  # noqa: E402
from ampt_cli.robots import make_robot  # noqa: E402
from ampt_cli.simulate import simulate  # noqa: E402
from ampt_cli.tracker import TrackOptions, track_batch  # noqa: E402
from ampt_cli.tracker.step import generic_step  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "dextar.toml"
REAL_TIME_MS = 4.0
TARGET_SINGLE_MS = 1.0
TARGET_BATCH_US = 50.0
N_BATCH = 216
NUMPY_BATCH_STEPS = 3  # captured batch steps timed with the numpy step


class _Capture:
    """The robot, with its fused step wrapped to keep some of the inputs it sees."""

    def __init__(self, robot, every: int):
        self._robot = robot
        self._every = every
        self._fused = robot.fused_step
        self.count = 0
        self.inputs = []

    def __getattr__(self, name):
        return getattr(self._robot, name)

    @property
    def fused_step(self):
        def step(params, inp, options):
            if self.count % self._every == self._every // 2:
                self.inputs.append(inp)
            self.count += 1
            return self._fused(params, inp, options)

        return step


def _track_timed(robot, specs, options, keep_rows=True):
    """track_batch with a timestamp after every step: (outcomes, seconds per step)."""
    stamps = []
    t0 = time.perf_counter()
    outcomes = track_batch(
        robot, specs, options, progress=lambda k, n: stamps.append(time.perf_counter()), keep_rows=keep_rows
    )
    return outcomes, np.diff(np.array([t0] + stamps))


def _stats_ms(per_step: np.ndarray) -> tuple[float, float]:
    s = per_step[1:] * 1e3  # step 1 also holds the initial contraction
    return float(np.median(s)), float(np.percentile(s, 95))


def _mark(ok: bool) -> str:
    return "meets" if ok else "MISSES"


def _best_of(fn, reps: int) -> float:
    best = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parallel", action="store_true", help="also time the parallel kernel")
    args = ap.parse_args()
    t_start = time.perf_counter()
    print(f"load average at start: {os.getloadavg()[0]:.1f} ({os.cpu_count()} CPUs)")

    # ---- the recording
    tmp = Path(tempfile.mkdtemp(prefix="ampt-bench-"))
    cfg0 = load_config(CONFIG, overrides={"simulator": {"rest_before": 0.9, "rest_after": 0.99}})
    sim = simulate("crossing", cfg0, tmp, "long", seed=11, alpha_deg=90.0, v_sing=0.779)
    log = tmp / "long.csv"
    cfg = config_for_log(CONFIG, log)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    base = TrackOptions.from_settings(cfg.tracker, robot.param_names)
    opt_numpy = dataclasses.replace(base, backend="numpy")
    opt_fused = dataclasses.replace(base, backend="fused")
    single = [prepare_run(rec, cfg, robot, name="single", tau_percent=10)]
    dom = single[0].domains
    steps = dom.n_steps if hasattr(dom, "n_steps") else len(dom.time)
    print(f"recording: {sim.duration:.3f} s, {steps} steps of {REAL_TIME_MS:g} ms, crossing at "
          f"{sim.crossing_times[0]:.3f} s (mode {sim.start_mode:+d} -> {sim.final_mode:+d})\n")

    # ---- warm-up
    t = time.perf_counter()
    fused = robot.fused_step
    t_import = time.perf_counter() - t
    if fused is None:
        sys.exit("numba is not installed: no fused step to time")
    from ampt_cli.robots import fivebar_fused

    t = time.perf_counter()
    fivebar_fused.warm_up()
    t_first = time.perf_counter() - t
    hits = sum(fivebar_fused._kernel_serial.stats.cache_hits.values())
    how = "loaded from the disk cache" if hits else "compiled (cached for the next runs)"
    print("warm-up (fused)")
    print(f"  import numba + fivebar_fused   {t_import * 1e3:9.1f} ms")
    print(f"  first kernel call              {t_first * 1e3:9.1f} ms   {how}\n")

    # ---- one run
    out_n, per_n = _track_timed(robot, single, opt_numpy)
    out_f, per_f = _track_timed(robot, single, opt_fused)
    assert out_n[0].verdict == out_f[0].verdict and out_n[0].steps == out_f[0].steps
    print(f"one run, {out_f[0].steps} steps through track_batch (verdict {out_f[0].verdict}, both backends)")
    print(f"  {'backend':8s} {'median ms/step':>15s} {'p95 ms/step':>12s} {'x real time':>12s}   target <= {TARGET_SINGLE_MS:g} ms/step")
    for name, per in (("numpy", per_n), ("fused", per_f)):
        med, p95 = _stats_ms(per)
        print(f"  {name:8s} {med:15.3f} {p95:12.3f} {REAL_TIME_MS / med:11.1f}x   {_mark(p95 <= TARGET_SINGLE_MS)} (p95)")
    med_n, _ = _stats_ms(per_n)
    med_f, _ = _stats_ms(per_f)
    print(f"  speed-up fused / numpy: {med_n / med_f:.0f}x\n")

    # ---- a batch of 216 runs
    taus = np.linspace(4.0, 25.0, N_BATCH)
    specs = [prepare_run(rec, cfg, robot, name=f"b{i}", tau_percent=float(t)) for i, t in enumerate(taus)]
    cap = _Capture(robot, every=max(1, steps // 8))
    # as a sweep runs it: summaries kept, per-step rows not built
    outs, per_b = _track_timed(cap, specs, opt_fused, keep_rows=False)
    run_steps = sum(o.steps for o in outs)
    verdicts = {v: sum(o.verdict == v for o in outs) for v in sorted({o.verdict for o in outs})}
    active = np.array([sum(o.steps >= k for o in outs) for k in range(1, len(per_b) + 1)])
    per_run_step = per_b / np.maximum(active, 1) * 1e6
    mean_b = float(per_b.sum() / run_steps * 1e6)
    print(f"batch of {N_BATCH} runs (ετ 4..25 %), {run_steps} run-steps, verdicts {verdicts}")
    print(f"  fused, through track_batch: {mean_b:7.1f} µs per run-step (mean), median step "
          f"{np.median(per_run_step[1:]):.1f}, p95 {np.percentile(per_run_step[1:], 95):.1f}   "
          f"target <= {TARGET_BATCH_US:g}: {_mark(mean_b <= TARGET_BATCH_US)}")

    inputs = cap.inputs
    params = robot.params
    n_rows = sum(i.x.shape[0] for i in inputs)
    t_f = sum(_best_of(lambda i=i: fivebar_fused.fused_step(robot, params, i, opt_fused), 3) for i in inputs)
    us_f = t_f / n_rows * 1e6
    some = inputs[:: max(1, len(inputs) // NUMPY_BATCH_STEPS)][:NUMPY_BATCH_STEPS]
    rows_n = sum(i.x.shape[0] for i in some)
    t_n = sum(_best_of(lambda i=i: generic_step(robot, params, i, opt_numpy), 1) for i in some)
    t_fs = sum(_best_of(lambda i=i: fivebar_fused.fused_step(robot, params, i, opt_fused), 3) for i in some)
    us_n = t_n / rows_n * 1e6
    print(f"  step function alone on {len(inputs)} captured batch steps (best of 3):")
    print(f"    numpy  {us_n:9.1f} µs per run-step (on {len(some)} of them)")
    print(f"    fused  {us_f:9.1f} µs per run-step   target <= {TARGET_BATCH_US:g}: {_mark(us_f <= TARGET_BATCH_US)}; "
          f"speed-up on the same steps {t_n / t_fs:.0f}x")
    if args.parallel:
        fivebar_fused.PARALLEL_MIN_RUNS = 1
        t = time.perf_counter()
        fivebar_fused.warm_up(parallel=True)
        t_pw = time.perf_counter() - t
        t_p = sum(_best_of(lambda i=i: fivebar_fused.fused_step(robot, params, i, opt_fused), 3) for i in inputs)
        fivebar_fused.PARALLEL_MIN_RUNS = None
        print(f"    fused, parallel kernel ({os.cpu_count()} CPUs): {t_p / n_rows * 1e6:9.1f} µs per run-step "
              f"(first call {t_pw:.1f} s), {t_f / t_p:.2f}x the serial kernel")
    print(f"\nload average at end: {os.getloadavg()[0]:.1f}; total {time.perf_counter() - t_start:.0f} s")


if __name__ == "__main__":
    main()
