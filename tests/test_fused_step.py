"""The compiled five-bar step (``FiveBar.fused_step``) against the numpy reference.

(a) On random step inputs cut from simulated recordings (boxes of random
    widths around the true state, the recording's joint and torque domains):
    both steps contain the truth; the verdict-relevant flags (proved, empty,
    mode) agree; the fused boxes are within 1.2x of the reference widths
    (what is seen: bit-for-bit the same bounds, and the same every other
    flag, whenever numpy's sin / cos are the C library's — checked, else
    that test is skipped).
(b) The soundness checks of ``test_tracker_soundness.py`` with
    ``backend="fused"`` (written again here, importing nothing from it).
(c) Off round-to-nearest the kernel takes the ``nextafter`` path and stays
    sound; ``auto`` falls back to numpy when numba is missing.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from sim_cases import read_truth
from ampt_cli.config import config_for_log, load_config
from ampt_cli.interval import Interval
from ampt_cli.io import read_recording
from ampt_cli.pipeline import prepare_run
from ampt_cli.robots import make_robot
from ampt_cli.tracker import TrackOptions, track_batch
from ampt_cli.tracker.run import _stepper
from ampt_cli.tracker.step import StepInput, generic_step

numba = pytest.importorskip("numba")
from ampt_cli.robots import fivebar_fused  # noqa: E402
from fenv import LIBM, MODES

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "dextar.toml"
TAUS = (1, 2, 5, 10, 15, 20, 25, 30)


BOXES = ("x_whole", "v_whole", "x_pred", "v_pred", "x", "v")
FLAGS = ("proved", "empty", "iterations", "mode", "unique", "alive", "near_type1", "inside")


def _fused(options: TrackOptions) -> TrackOptions:
    return dataclasses.replace(options, backend="fused")


# ------------------------------------------------------------------ (a) random step inputs
class Source:
    """One recording at one ετ: its run spec, truth, and the robot."""

    def __init__(self, log: Path, tau: float):
        cfg = config_for_log(CONFIG, log)
        self.robot = make_robot(cfg.robot)
        rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
        self.spec = prepare_run(rec, cfg, self.robot, tau_percent=tau)
        dom = self.spec.domains  # a DomainSource (made in chunks) or the JointDomains themselves
        self.domains = dom.chunk(0, dom.n_steps) if hasattr(dom, "chunk") else dom
        self.options = TrackOptions.from_settings(cfg.tracker, self.robot.param_names)
        self.truth, self.fine, _ = read_truth(log)
        self.t = self.truth.time.to_numpy()
        self.ft = self.fine.time.to_numpy()

    def state(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        r = self.truth.iloc[i]
        return np.array([r.x, r.y]), np.array([r.vx, r.vy])


def _box(rng, c: np.ndarray, half_lo: float, half_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """A box holding ``c``, of random half-widths, not centred on it."""
    half = np.exp(rng.uniform(np.log(half_lo), np.log(half_hi), c.shape))
    centre = c + rng.uniform(-0.8, 0.8, c.shape) * half
    return centre - half, centre + half


def random_inputs(rng, sources: list[Source], n: int):
    """``n`` rows: (source, step index k) and the StepInput over them."""
    picks = []
    cols = {a: ([], []) for a in ("x", "v", "h", "q_step", "qd_step", "qdd_step", "tau_step", "q_end", "qd_end")}
    eps = []
    for _ in range(n):
        s = sources[rng.integers(len(sources))]
        d = s.domains
        k = int(rng.integers(0, len(d.time)))
        x, v = s.state(k)  # truth at t_{k-1} = sample k
        xb = _box(rng, x, 2e-5, 1.5e-3)
        vb = _box(rng, v, 5e-4, 5e-2)
        picks.append((s, k))
        for name, (lo, hi) in (("x", xb), ("v", vb)):
            cols[name][0].append(lo)
            cols[name][1].append(hi)
        for name in cols:
            if name in ("x", "v"):
                continue
            a = getattr(d, name)
            cols[name][0].append(a.lo[k])
            cols[name][1].append(a.hi[k])
        eps.append(s.spec.platform_force)

    def iv(name):
        return Interval._unsafe(np.array(cols[name][0]), np.array(cols[name][1]))

    inp = StepInput(
        x=iv("x"), v=iv("v"), h=iv("h"), q=iv("q_step"), qd=iv("qd_step"), qdd=iv("qdd_step"),
        tau=iv("tau_step"), q_end=iv("q_end"), qd_end=iv("qd_end"), eps_w=np.array(eps),
    )
    return picks, inp


def _assert_sound(res, picks, label):
    """Truth at t_k in the end boxes, 1 kHz truth in the whole-step box, no wrong mode."""
    for j, (s, k) in enumerate(picks):
        if not res.proved[j]:
            continue
        x, v = s.state(k + 1)
        for name, c in (("x_pred", x), ("v_pred", v)):
            b = getattr(res, name)
            assert np.all((b.lo[j] <= c) & (c <= b.hi[j])), f"{label} row {j}: truth outside {name}"
        if res.alive[j] > 0:
            assert np.all((res.x.lo[j] <= x) & (x <= res.x.hi[j])), f"{label} row {j}: truth outside x"
            assert np.all((res.v.lo[j] <= v) & (v <= res.v.hi[j])), f"{label} row {j}: truth outside v"
            if res.mode[j] != 0:
                assert res.mode[j] == s.truth["mode"].iloc[k + 1], f"{label} row {j}: wrong mode certified"
        t0, t1 = s.t[k], s.t[k + 1]
        sel = s.fine[(s.ft >= t0 - 1e-9) & (s.ft <= t1 + 1e-9)]
        for c, col in ((0, "x"), (1, "y")):
            vals = sel[col].to_numpy()
            assert np.all((res.x_whole.lo[j, c] <= vals) & (vals <= res.x_whole.hi[j, c])), f"{label} row {j}: {col}"
        for c, col in ((0, "vx"), (1, "vy")):
            vals = sel[col].to_numpy()
            assert np.all((res.v_whole.lo[j, c] <= vals) & (vals <= res.v_whole.hi[j, c])), f"{label} row {j}: {col}"


def _libm_trig_is_numpys() -> bool:
    """The bit-for-bit claim needs numpy's float64 sin / cos to be the C library's."""
    probe = np.random.default_rng(0).uniform(-7, 7, 20000)
    from numba import njit

    @njit
    def trig(a):
        out = np.empty((2, a.size))
        for i in range(a.size):
            out[0, i] = math.sin(a[i])
            out[1, i] = math.cos(a[i])
        return out

    o = trig(probe)
    return bool(np.array_equal(o[0], np.sin(probe)) and np.array_equal(o[1], np.cos(probe)))


@pytest.fixture(scope="module")
def sources(recordings):
    # ετ at which the simulated model error is within the bounds (the truth checks need it)
    return [Source(recordings / f"{name}.csv", tau) for name in ("crossing90", "bounce75", "inside") for tau in (10, 25)]


@pytest.fixture(scope="module")
def batches(sources):
    rng = np.random.default_rng(2024)
    out = []
    for _ in range(4):
        picks, inp = random_inputs(rng, sources, 48)
        robot, options = sources[0].robot, sources[0].options
        g = generic_step(robot, robot.params, inp, options)
        f = robot.fused_step(robot.params, inp, options)
        out.append((picks, inp, g, f))
    return out


def test_random_steps_both_sound(batches):
    for picks, _, g, f in batches:
        _assert_sound(g, picks, "numpy")
        _assert_sound(f, picks, "fused")


def test_random_steps_flags_agree(batches):
    for _, _, g, f in batches:
        for name in ("proved", "empty", "mode"):
            assert np.array_equal(getattr(g, name), getattr(f, name)), name
        assert np.array_equal(g.alive > 0, f.alive > 0)
        assert f.proved.dtype == bool and f.mode.dtype == g.mode.dtype and f.iterations.dtype == g.iterations.dtype
    proved = sum(int(g.proved.sum()) for _, _, g, _ in batches)
    assert proved > 100, "too few proved rows to compare"


def test_random_steps_widths_within_a_small_factor(batches):
    ratios = []
    for _, _, g, f in batches:
        m = g.proved & f.proved
        for name in BOXES:
            a, b = getattr(g, name), getattr(f, name)
            if name in ("x", "v"):
                rows = m & (g.alive > 0) & (f.alive > 0)
            else:
                rows = m
            wa = (a.hi - a.lo)[rows]
            wb = (b.hi - b.lo)[rows]
            ok = (wa > 0) & np.isfinite(wa) & np.isfinite(wb)
            ratios.extend((wb[ok] / wa[ok]).ravel())
    ratios = np.array(ratios)
    assert ratios.size > 500
    assert ratios.max() <= 1.2 and ratios.min() >= 1 / 1.2, (ratios.min(), ratios.max())


@pytest.mark.skipif(not _libm_trig_is_numpys(), reason="numpy's sin/cos are not the C library's here")
def test_random_steps_bit_for_bit(batches):
    for _, _, g, f in batches:
        for name in FLAGS:
            assert np.array_equal(getattr(g, name), getattr(f, name)), name
        m = g.proved
        for name in BOXES:
            a, b = getattr(g, name), getattr(f, name)
            assert np.array_equal(a.lo[m], b.lo[m], equal_nan=True) and np.array_equal(a.hi[m], b.hi[m], equal_nan=True), name


def test_fast_and_nextafter_paths_agree_at_nearest(batches):
    """Under round-to-nearest the cheap formula is nextafter: forcing either path gives the same floats."""
    picks, inp, _, f = batches[0]
    robot, options = picks[0][0].robot, picks[0][0].options
    a = fivebar_fused.fused_step(robot, robot.params, inp, options, fast=True)
    b = fivebar_fused.fused_step(robot, robot.params, inp, options, fast=False)
    for name in BOXES:
        assert np.array_equal(getattr(a, name).lo, getattr(b, name).lo, equal_nan=True)
        assert np.array_equal(getattr(a, name).hi, getattr(b, name).hi, equal_nan=True)
    for name in FLAGS:
        assert np.array_equal(getattr(a, name), getattr(b, name))


def _row(inp: StepInput, j: int) -> StepInput:
    take = lambda a: Interval._unsafe(a.lo[j:j + 1].copy(), a.hi[j:j + 1].copy())  # noqa: E731
    return StepInput(*(take(a) for a in (inp.x, inp.v, inp.h, inp.q, inp.qd, inp.qdd, inp.tau, inp.q_end, inp.qd_end)),
                     eps_w=inp.eps_w[j:j + 1].copy())


def test_a_run_does_not_depend_on_its_batch(batches):
    """Each run follows its own history: alone or in a batch, the same floats."""
    picks, inp, _, f = batches[1]
    robot, options = picks[0][0].robot, picks[0][0].options
    for j in range(0, len(picks), 5):
        one = robot.fused_step(robot.params, _row(inp, j), options)
        for name in BOXES:
            a, b = getattr(one, name), getattr(f, name)
            assert np.array_equal(a.lo[0], b.lo[j], equal_nan=True) and np.array_equal(a.hi[0], b.hi[j], equal_nan=True)
        for name in FLAGS:
            assert getattr(one, name)[0] == getattr(f, name)[j], name


def test_empty_batch_and_one_run(sources):
    rng = np.random.default_rng(5)
    picks, inp = random_inputs(rng, sources, 1)
    robot, options = sources[0].robot, sources[0].options
    f = robot.fused_step(robot.params, inp, options)
    g = generic_step(robot, robot.params, inp, options)
    assert f.x.shape == (1, 2) and f.proved.shape == (1,)
    assert np.array_equal(f.proved, g.proved) and np.array_equal(f.mode, g.mode)
    none = StepInput(*(Interval._unsafe(a.lo[:0], a.hi[:0]) for a in (inp.x, inp.v, inp.h, inp.q, inp.qd, inp.qdd,
                                                                       inp.tau, inp.q_end, inp.qd_end)),
                     eps_w=inp.eps_w[:0])
    e = robot.fused_step(robot.params, none, options)
    assert e.x.shape == (0, 2) and e.alive.shape == (0,)


# ------------------------------------------------------------------ (c) rounding modes, fallback
# the `rounding` fixture (every CPU rounding mode in turn) is in conftest.py


@pytest.fixture(scope="module")
def small_batch(sources):
    rng = np.random.default_rng(99)
    return random_inputs(rng, sources, 12)


def test_step_takes_the_nextafter_path_off_nearest_and_stays_sound(small_batch, rounding):
    picks, inp = small_batch
    # fresh objects: FiveBar caches trig enclosures by object identity, across modes
    inp = StepInput(*(a.copy() for a in (inp.x, inp.v, inp.h, inp.q, inp.qd, inp.qdd, inp.tau, inp.q_end, inp.qd_end)),
                    eps_w=inp.eps_w.copy())
    robot, options = picks[0][0].robot, picks[0][0].options
    res = robot.fused_step(robot.params, inp, options)  # probes the mode itself
    forced = fivebar_fused.fused_step(robot, robot.params, inp, options, fast=rounding == "nearest")
    for name in BOXES:
        assert np.array_equal(getattr(res, name).lo, getattr(forced, name).lo, equal_nan=True), name
        assert np.array_equal(getattr(res, name).hi, getattr(forced, name).hi, equal_nan=True), name
    ref = generic_step(robot, robot.params, inp, options)  # nextafter in this mode too
    assert np.array_equal(res.proved, ref.proved) and np.array_equal(res.mode, ref.mode)
    if _libm_trig_is_numpys():
        m = ref.proved
        for name in BOXES:
            assert np.array_equal(getattr(res, name).lo[m], getattr(ref, name).lo[m], equal_nan=True), name
    LIBM.fesetround(MODES["nearest"])  # pandas and the checks in the usual mode
    _assert_sound(res, picks, f"fused, rounding {rounding}")
    assert res.proved.sum() >= 6


def test_auto_backend_falls_back_without_numba(monkeypatch):
    robot = make_robot(load_config(CONFIG).robot)
    assert callable(robot.fused_step)
    import ampt_cli.robots as robots_pkg

    # as if numba were not installed: importing it (and so fivebar_fused) raises ImportError
    monkeypatch.setitem(sys.modules, "numba", None)
    monkeypatch.delitem(sys.modules, "ampt_cli.robots.fivebar_fused")
    monkeypatch.delattr(robots_pkg, "fivebar_fused")
    assert robot.fused_step is None
    step = _stepper(robot, TrackOptions(backend="auto"))
    assert step is not robot.fused_step and callable(step)
    with pytest.raises(ValueError):
        _stepper(robot, TrackOptions(backend="fused"))


def test_tracker_outcomes_equal_the_numpy_backend(recordings):
    log = recordings / "crossing90.csv"
    cfg = config_for_log(CONFIG, log)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    specs = [prepare_run(rec, cfg, robot, name=f"c@{t}", tau_percent=t) for t in (2, 10, 30)]
    opts = TrackOptions.from_settings(cfg.tracker, robot.param_names)
    ref = track_batch(robot, specs, dataclasses.replace(opts, backend="numpy"))
    out = track_batch(robot, specs, _fused(opts))
    for a, b in zip(ref, out):
        assert a.to_dict()["verdict"] == b.to_dict()["verdict"]
        assert a.to_dict()["final_mode"] == b.to_dict()["final_mode"]
        assert len(a.rows) == len(b.rows)
        for ra, rb in zip(a.rows, b.rows):
            for key in ("mode", "cells", "unique", "near_type1", "flow_iterations"):
                assert ra[key] == rb[key], key
            for key in ("x_lo", "x_hi", "y_lo", "y_hi", "vx_lo", "vx_hi", "vy_lo", "vy_hi"):
                assert math.isclose(ra[key], rb[key], rel_tol=1e-12, abs_tol=1e-15), key


# (b) the soundness suite (truth in every box, no false positive, ...) runs on
# the compiled step in tests/test_tracker_soundness.py, parametrized by backend.


def test_parallel_kernel_equals_the_serial_one(batches, monkeypatch):
    """Large batches take the threaded kernel: same floats, same flags as the serial one."""
    for picks, inp, _, serial in batches:
        robot, options = picks[0][0].robot, picks[0][0].options
        monkeypatch.setattr(fivebar_fused, "PARALLEL_MIN_RUNS", 1)
        par = robot.fused_step(robot.params, inp, options)
        monkeypatch.setattr(fivebar_fused, "PARALLEL_MIN_RUNS", None)
        for name in FLAGS:
            assert np.array_equal(getattr(par, name), getattr(serial, name)), name
        for name in BOXES:
            a, b = getattr(par, name), getattr(serial, name)
            assert np.array_equal(a.lo, b.lo, equal_nan=True) and np.array_equal(a.hi, b.hi, equal_nan=True), name
